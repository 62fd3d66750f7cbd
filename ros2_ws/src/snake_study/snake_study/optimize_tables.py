"""The optimisation tables read back: rows of sweep and optimize tables normalised, fronts in
(log10 speed, log10 efficiency), reference points, the hypervolume table of optimisers against
random sampling, and the lifting patterns' table (HV and efficiency gains at three speeds)."""

from __future__ import annotations

import math
import os
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
from snake_model.spec import GAIT_TABLE, GAITS, SHORT

from snake_study.fronts import load_table
from snake_study.hypervolume import REF_MARGIN, hypervolume, log_points, plausible
from snake_study.pareto import _log_eval, pareto_front

Rows = list[dict[str, Any]]
LABEL = {**SHORT, "pattern": "patterns"}
GAIN_QUANTILES = (0.25, 0.5, 0.75)  # of the common log-speed range: the three fixed speeds


def _text(v: Any) -> str:
    if isinstance(v, float):
        return "" if math.isnan(v) else (str(int(v)) if v.is_integer() else str(v))
    return str(v)


def normalise(rows: Rows) -> Rows:
    """Rows of sweep or optimize tables with the optimize columns filled in: a sweep table is
    random sampling of the paper's criteria."""
    out = []
    for r in rows:
        r = dict(r)
        r["search"] = _text(r.get("search", "")) or r["gait"]
        r["method"] = _text(r.get("method", "")) or "random"
        r["pattern"] = _text(r.get("pattern", "")) or "paper"
        r["seed"] = _text(r.get("seed", "")) or "sweep"
        r["env"] = str(r["env"])
        out.append(r)
    return out


def load(paths: Sequence[str | os.PathLike[str]]) -> Rows:
    return normalise([r for p in paths for r in load_table(p)])


def ok_rows(rows: Rows) -> Rows:
    return [r for r in rows if r.get("status") == "ok"
            and plausible(float(r["speed"]), float(r["efficiency"]))]


def log_front(rows: Rows) -> np.ndarray:
    """(k, 2) log10 (speed, efficiency) of the Pareto front of the rows that ran ok."""
    ok = ok_rows(rows)
    if not ok:
        return np.empty((0, 2))
    s, e = np.array([r["speed"] for r in ok]), np.array([r["efficiency"] for r in ok])
    i = pareto_front(s, e)
    return log_points(s[i], e[i])


def _trial_order(rows: Rows) -> Rows:
    """By trial; a sweep table (no trials, rows in completion order) by case_id, a hash: a
    random order that does not depend on which worker finished first."""
    if all(isinstance(r.get("trial"), float) and math.isfinite(r["trial"]) for r in rows):
        return sorted(rows, key=lambda r: r["trial"])
    return sorted(rows, key=lambda r: str(r["case_id"]))


def groups(rows: Rows) -> dict[tuple[str, str, str, str], Rows]:
    """(env, search, method, seed) -> rows in trial order."""
    out: dict[tuple[str, str, str, str], Rows] = {}
    for r in rows:
        out.setdefault((r["env"], r["search"], r["method"], r["seed"]), []).append(r)
    return {k: _trial_order(v) for k, v in sorted(out.items())}


def reference_points(rows: Rows) -> dict[str, tuple[tuple[float, float], str]]:
    """Per environment, REF_MARGIN decades below the worst point of the random fronts of the
    three gaits (paper criteria), or of every paper-criteria front where no random rows are."""
    out = {}
    for env in sorted({r["env"] for r in rows}):
        paper = [r for r in rows if r["env"] == env and r["pattern"] == "paper"
                 and r["search"] in GAITS]
        rnd = [r for r in paper if r["method"] == "random"]
        base, src = (rnd, "random fronts") if ok_rows(rnd) else (paper, "paper-criteria fronts")
        fr = [log_front([r for r in base if r["gait"] == g]) for g in GAITS]
        pts = np.concatenate(fr)
        if pts.size == 0:
            continue
        lo = pts.min(axis=0)
        out[env] = ((float(lo[0] - REF_MARGIN), float(lo[1] - REF_MARGIN)), src)
    return out


def hv_table(rows: Rows, refs: Mapping[str, tuple[tuple[float, float], str]]) -> list[dict]:
    """Per (env, gait): the random baseline's HV at its full size and at the optimisers'
    budget (disjoint blocks), and each optimiser's HV per seed."""
    g = groups(rows)
    out = []
    for env, (ref, _) in refs.items():
        for gait in GAITS:
            rnd = [v for (e, s, m, _), v in g.items() if (e, s, m) == (env, gait, "random")]
            opt = {(m, seed): v for (e, s, m, seed), v in g.items()
                   if (e, s) == (env, gait) and m != "random"}
            if not rnd and not opt:
                continue
            budget = max((len(v) for v in opt.values()), default=150)
            base = max(rnd, key=len) if rnd else []
            blocks = [base[k:k + budget] for k in range(0, len(base) - budget + 1, budget)]
            hb = [hypervolume(log_front(b), ref) for b in blocks]
            methods: dict[str, list[float]] = {}
            for (m, _seed), v in sorted(opt.items()):
                methods.setdefault(m, []).append(hypervolume(log_front(v), ref))
            out.append({"env": env, "gait": gait, "n_random": len(base), "budget": budget,
                        "hv_random": hypervolume(log_front(base), ref) if base else math.nan,
                        "hv_random_budget": hb, "methods": methods})
    return out


def pattern_table(rows: Rows, refs: Mapping[str, tuple[tuple[float, float], str]]) -> list[dict]:
    """Per environment with a pattern search: HV of the patterns' front, of the paper's
    sidewinding and sinus-lifting fronts (every paper-criteria row of the env) and their
    union; efficiency gains of the patterns over the better paper front at three speeds."""
    out = []
    for env, (ref, _) in refs.items():
        pat = [r for r in rows if r["env"] == env and r["search"] == "pattern"]
        if not pat:
            continue
        paper = {g: [r for r in rows if r["env"] == env and r["pattern"] == "paper"
                     and r["gait"] == g] for g in GAITS}
        lifting = [r for r in ok_rows(pat) if lifts(r)]
        pf = log_front(lifting)
        best = log_front(paper["sidewinding"] + paper["sinus_lifting"])
        row = {"env": env, "n": len(pat),
               "infeasible": sum(r.get("status") == "infeasible" for r in pat),
               "hv_patterns": hypervolume(pf, ref),
               "hv_patterns_all": hypervolume(log_front(pat), ref),
               "hv_sw": hypervolume(log_front(paper["sidewinding"]), ref),
               "hv_sl": hypervolume(log_front(paper["sinus_lifting"]), ref),
               "hv_paper": hypervolume(best, ref),
               "hv_lu": hypervolume(log_front(paper["lateral_undulation"]), ref),
               "hv_all": hypervolume(log_front([r for g in GAITS for r in paper[g]]), ref),
               "lifting": len(lifting), "gains": [], "best": []}
        ok = lifting
        if pf.size and best.size:
            lo, hi = max(pf[0, 0], best[0, 0]), min(pf[-1, 0], best[-1, 0])
            for q in GAIN_QUANTILES if lo <= hi else ():
                lv = lo + q * (hi - lo)
                v = np.array([10 ** lv])
                gain = 10 ** (_log_eval((10 ** pf[:, 0], 10 ** pf[:, 1]), v, "loglinear")[0]
                              - _log_eval((10 ** best[:, 0], 10 ** best[:, 1]), v,
                                          "loglinear")[0])
                near = min(ok, key=lambda r: abs(math.log10(r["speed"]) - lv)
                           if _on_front(r, pf) else math.inf)
                row["gains"].append((float(10 ** lv), float(gain)))
                row["best"].append(near)
        out.append(row)
    return out


def lifts(r: Mapping[str, Any]) -> bool:
    return bool(pattern_of(r).lifts_any(float(r["T"]), int(r["links"]), str(r["end_links"])))


def _on_front(r: Mapping[str, Any], front: np.ndarray) -> bool:
    p = (math.log10(r["speed"]), math.log10(r["efficiency"]))
    return bool(np.any(np.all(np.isclose(front, p, rtol=0, atol=1e-12), axis=1)))


def pattern_of(r: Mapping[str, Any]) -> Any:
    from snake_model.gait.rules import grounding_rule
    return grounding_rule(r["gait"], float(r["k_phi"]), float(r["phase"]), int(r["windows"]))


def describe(r: Mapping[str, Any]) -> str:
    direction = "on" if GAIT_TABLE[r["gait"]].direction else "off"
    none = "" if lifts(r) else " (lifts no link: lateral undulation)"
    phase = float(r["phase"])
    if direction == "off":  # |w| is the same at delta and delta + pi: one rule
        phase = (phase + 0.5 * math.pi) % math.pi - 0.5 * math.pi
    return (f"k_phi {float(r['k_phi']):.3f}, direction {direction}, "
            f"phase {phase:.3f} rad, "
            f"windows {int(r['windows'])}, "
            f"alpha {float(r['alpha']):.3f} rad, omega {float(r['omega']):.3g} rad/s{none}")
