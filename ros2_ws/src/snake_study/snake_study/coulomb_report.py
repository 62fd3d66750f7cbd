"""docs/results.md, "Coulomb friction: does the qualitative picture hold?": the sec V.D claims
under Coulomb friction (its converged default, the set-valued step) beside the viscous ones,
claim by claim; and, on a few samples, how far regularised RK4 is from that limit.

Three analyses are set side by side, every number computed from the tables: the full viscous
study (the paper's sampling), the viscous law on the Coulomb table's own samples (the same
(omega, alpha) draws, the same omega range: what the law alone changes), and the Coulomb
table. Whether the Coulomb fronts are resolved is shown by the verdicts of half of its samples
beside all of them.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np
from snake_model.spec import LIFTING

from snake_study.fronts import LABEL, Rows, analyse

Claim = dict[str, str]

# What the Coulomb tables show, in words: written from the tables of this revision (make
# sweep) and quoting no number; reread it against the tables when they change.
DISCUSSION = [
    "What the tables say, and what drives it (no number is typed here; they are in the tables "
    "below). The Coulomb tables are the converged law (the set-valued step, epsilon = 0); until "
    "2026-12-24 they were regularised RK4 at epsilon = 1e-3 on twice as many samples, and where "
    "a statement below differs from what those tables said, it says so:",
    "",
    "- **The qualitative picture changes, in one direction: lateral undulation gains.** Under "
    "Coulomb friction the LU/SL switch moves to higher speeds by a factor of a few in every "
    "environment, and so does the LU/SW switch wherever LU wins below it under both laws "
    "((h)'s upper LU/SW switch barely moves); LU wins over the whole sampled range "
    "against SW in two environments, and it becomes the gait that wins the widest span of the "
    "speeds all three gaits reach in half the environments, where sinus-lifting was in every "
    "environment that has a winner under the viscous law. The paper's statement that the "
    "qualitative properties do not change is not borne out by this model; Mehta et al.'s "
    "finding that energy-optimal serpentine motion depends on the friction model is. "
    "*Versus the RK4 tables:* the change is "
    "smaller at the limit. LU/SL keeps the viscous order (LU below, SL above) in every "
    "environment, where the RK4 tables had extra LU/SL switches in the high-friction ones; LU "
    "is the best gait over the common speeds in four environments, not five ((b) goes back to "
    "SL); LU/SW keeps its order in (e).",
    "- **What drives it: lateral undulation nearly stops slipping sideways.** With dry friction "
    "several times larger across the links than along them, a link that slips sideways meets "
    "the full mu_y p however slowly it slips, so the body moves almost in its own track. Under "
    "the viscous law any force needs a slip in proportion. So on the same samples LU gains "
    "more speed than the lifting gaits, whose grounded links slide, while the energy costs "
    "grow by less than the speeds in all three gaits alike: its front moves to higher speeds, "
    "and the switches with it. (Unchanged from the RK4 tables.)",
    "- **What holds.** The pitch-energy claims: E_pitch/E_total is larger for sidewinding than "
    "for sinus-lifting and falls with speed under both laws (the pitch heat does not depend on "
    "friction; its share is smaller where friction costs more). The first is the one verdict "
    "that is not the same on half the Coulomb samples, so it is the least resolved here; on "
    "the RK4 tables it was the same on half of theirs. Sinus-lifting beats sidewinding "
    "over the whole sampled range in (a), (c), (e) under Coulomb; in (g) sidewinding now wins "
    "below a switch (RK4: SL over the whole range in all four). In (d), (f), (h) the SW/SL "
    "switch lies higher than under the viscous law, and in (b) SL wins throughout.",
    "- **The c_yo-doubling claim differs, both ways.** (f) -> (h) helps sidewinding far more "
    "than sinus-lifting (as under RK4); (e) -> (g) now helps sinus-lifting far more than "
    "sidewinding, the ratio of the gains below the paper's band (RK4: near it). "
    "(f) -> (h) rests on the small high-friction tables.",
    "- **How far to trust it.** The figures are the epsilon -> 0 limit at T/2048, within 1e-3 "
    "of it on the check cases (docs/model.md), so no verdict here carries a regularisation "
    "bias. The verdicts are the RK4 tables' claim by claim; what moved is the picture table "
    "(switch orders, best gaits). This run cannot say how much of that is the law and how much "
    "the halved sample set: RK4 at 1e-3 on these same samples was not run. On the samples of "
    "the subsection below, RK4 at 1e-4 and at 1e-3 gives the same verdicts as the limit and "
    "median efficiencies within a few percent of it (SL in (f), (h) furthest), but those "
    "samples start at omega 3.6 rad/s; at the check case (omega 5 in (f)) RK4's LU and SL "
    "energies at 1e-4 are several to tens of percent off the limit (docs/model.md), and the "
    "slips shrink with omega while epsilon is fixed, so that bias should grow at the slow "
    "ends, which only the limit tables cover. The high-friction tables are small and start "
    "at a higher omega, so they do not "
    "reach the lowest speeds.",
]


def _verdicts(claims: Sequence[Claim]) -> dict[str, str]:
    return {c["id"]: c["verdict"] for c in claims}


def _samples(rows: Rows) -> dict[tuple[float, float], list[dict[str, Any]]]:
    per: dict[tuple[float, float], list[dict[str, Any]]] = {}
    for r in rows:
        per.setdefault((float(r["omega"]), float(r["alpha"])), []).append(r)
    return per


def half(rows: Rows) -> Rows:
    """The rows of every other (omega, alpha) sample, in the order of omega then alpha."""
    per = _samples(rows)
    keep = sorted(per)[::2]
    return [r for k in keep for r in per[k]]


def _count(rows: Rows, status: str = "ok") -> int:
    return sum(r.get("status") == status for r in rows)


def _range(rows: Rows, key: str) -> str:
    vals = [float(r[key]) for r in rows if isinstance(r.get(key), float)
            and math.isfinite(r[key])]
    return f"{min(vals):.3g}-{max(vals):.3g}" if vals else "-"


def _pitch_share(rows: Rows) -> str:
    """Median E_pitch / E_total of the ok runs, per lifting gait."""
    parts = []
    for gait in LIFTING:
        r = [float(x["E_pitch"]) / float(x["E_total"]) for x in rows
             if x.get("gait") == gait and x.get("status") == "ok" and float(x["E_total"]) > 0]
        parts.append(f"{LABEL[gait]} {np.median(r):.3f}" if r else f"{LABEL[gait]} -")
    return ", ".join(parts)


def _median_ratio(num: Rows, den: Rows, key: str) -> str:
    """Median over the shared (gait, env, omega, alpha) runs of num[key] / den[key], per gait."""
    index = {(r["gait"], r["env"], r["omega"], r["alpha"]): r for r in den
             if r.get("status") == "ok"}
    parts = []
    for gait, lab in LABEL.items():
        vals = []
        for r in num:
            d = index.get((r["gait"], r["env"], r["omega"], r["alpha"]))
            if r.get("gait") == gait and r.get("status") == "ok" and d is not None:
                with np.errstate(divide="ignore", invalid="ignore"):
                    vals.append(float(r[key]) / float(d[key]))
        vals = [v for v in vals if math.isfinite(v)]
        parts.append(f"{lab} x{np.median(vals):.4g}" if vals else f"{lab} -")
    return ", ".join(parts)


def _integration(r: dict[str, Any]) -> tuple[str, float, int | None]:
    """How a Coulomb row was integrated: (integrator, slip speed, steps per period); a row
    from before the integrator column is RK4's (steps None: not recorded). The set-valued
    step has no slip speed: 0 (the limit epsilon -> 0)."""
    integrator = str(r.get("integrator") or "rk4")
    steps = r.get("steps_per_period")
    steps = int(float(steps)) if steps not in (None, "") else None
    eps = 0.0 if integrator == "set-valued" else float(r.get("slip_speed"))
    return integrator, eps, steps


def _how(integrator: str, eps: float, steps: int | None) -> str:
    """'the set-valued step (epsilon = 0) at T/2048', 'rk4 at epsilon 0.001', ..."""
    at = f" at T/{steps}" if steps else ""
    if integrator == "set-valued":
        return f"the set-valued step (epsilon = 0){at}"
    return f"{integrator} at epsilon {eps:g}" + (at if integrator != "rk4" else "")


def _key(r: dict[str, Any]) -> tuple:
    return (r.get("gait"), r.get("env"), r.get("omega"), r.get("alpha"))


def same_runs(rows: Rows, like: Rows) -> Rows:
    """The rows of ``rows`` whose (gait, env, omega, alpha) is among those of ``like``."""
    keys = {_key(r) for r in like}
    return [r for r in rows if _key(r) in keys]


def epsilon_lines(rows: Rows, evaluate: Any) -> list[str]:
    """The claims and the figures of one set of samples at two or more slip speeds (the
    set-valued step's rows at epsilon 0: the limit), the finest first."""
    by_eps: dict[float, Rows] = {}
    how: dict[float, str] = {}
    for r in rows:
        integrator, e, steps = _integration(r)
        by_eps.setdefault(e, []).append(r)
        how.setdefault(e, _how(integrator, e, steps))
    if len(by_eps) < 2:
        return []
    eps = sorted(by_eps)
    fine = by_eps[eps[0]]
    verdicts = {e: evaluate(analyse(by_eps[e])) for e in eps}
    groups: dict[str, list[str]] = {}
    for env in sorted({str(r["env"]) for r in fine}):
        rows_e = [r for r in fine if str(r["env"]) == env]
        groups.setdefault(f"{len(_samples(rows_e))} samples, omega {_range(rows_e, 'omega')} "
                          "rad/s", []).append(env)
    ratios = []
    for e in eps[1:]:
        per = []
        for envs in groups.values():
            f_e = [r for r in fine if str(r["env"]) in envs]
            c_e = [r for r in by_eps[e] if str(r["env"]) in envs]
            per.append(f"({', '.join(envs)}): efficiency "
                       + _median_ratio(c_e, f_e, "efficiency")
                       + ", speed " + _median_ratio(c_e, f_e, "speed"))
        ratios.append(f"epsilon {e:g} / {eps[0]:g}: " + "; ".join(per))
    lines = ["### How far is the regularised RK4 path from the limit?", "",
             "The same samples integrated as " + ", ".join(how[e] for e in eps) + " (m/s): "
             + "; ".join(f"({', '.join(envs)}) {label}" for label, envs in groups.items())
             + ". Median ratios over the shared runs, " + "; ".join(ratios) + ".", "",
             "| claim | " + " | ".join(f"epsilon {e:g}" + (" (the limit)" if e == 0 else "")
                                       for e in eps) + " |",
             "|---|" + "---|" * len(eps)]
    for i, c in enumerate(verdicts[eps[0]]):
        cells = " | ".join(f"{verdicts[e][i]['ours']} (**{verdicts[e][i]['verdict']}**)"
                           for e in eps)
        lines.append(f"| {c['claim']} | {cells} |")
    data = [i for i in range(len(verdicts[eps[0]]))
            if all(verdicts[e][i]["verdict"] != "no data" for e in eps)]
    same = sum(len({verdicts[e][i]["verdict"] for e in eps}) == 1 for i in data)
    lines += ["", f"{same} of the {len(data)} verdicts with data at every epsilon are the same "
              "at every epsilon on these samples.", ""]
    return lines


def _winners(an: dict[str, Any], env: str, pair: str) -> tuple[list[str], list[float]]:
    c = an["envs"].get(env, {}).get("crossings", {}).get(pair)
    if not c or not c["envelope"]:
        return [], []
    return [w for _, _, w in c["envelope"]], list(c["switches"])


def picture_lines(an_v: dict[str, Any], an_c: dict[str, Any], label_v: str) -> list[str]:
    """Environment by environment, the qualitative picture under each law: which gait wins
    along each pair's joint envelope (slow to fast) and at which switch speeds, and which gait
    wins the widest span of the speeds all three reach."""
    lines = [f"The picture environment by environment ({label_v} -> Coulomb): the winners "
             "along each pair's joint envelope, slow to fast, with the switch speeds [m/s], "
             "and the gait that wins the widest span of the speeds all three gaits reach.", "",
             "| env | LU vs SW | SL vs SW | LU vs SL | best over the common speeds |",
             "|---|---|---|---|---|"]
    same: dict[str, int] = {}
    envs = sorted(set(an_v["envs"]) & set(an_c["envs"]))
    for env in envs:
        cells = []
        for pair in ("LU-SW", "SL-SW", "LU-SL"):
            (wv, sv), (wc, sc) = _winners(an_v, env, pair), _winners(an_c, env, pair)
            fmt = lambda w, sp: ("/".join(w) or "-") + (  # noqa: E731
                f" ({', '.join(f'{x:.2g}' for x in sp)})" if sp else "")
            mark = "same order" if wv == wc and wv else "**changes**"
            same[pair] = same.get(pair, 0) + (wv == wc and bool(wv))
            cells.append(f"{fmt(wv, sv)} -> {fmt(wc, sc)}: {mark}")
        bv = an_v["envs"][env]["best_common"] or "-"
        bc = an_c["envs"][env]["best_common"] or "-"
        same["best"] = same.get("best", 0) + (bv == bc)
        cells.append(f"{bv} -> {bc}" + ("" if bv == bc else " (**changes**)"))
        lines.append(f"| ({env}) | " + " | ".join(cells) + " |")
    lines += ["", "Same order of winners in " + ", ".join(
        f"{same.get(k, 0)} of {len(envs)} environments for {k}" for k in
        ("LU-SW", "SL-SW", "LU-SL")) + f"; the same best gait in {same.get('best', 0)} of "
        f"{len(envs)}.", ""]
    return lines


def coulomb_section(viscous_claims: Sequence[Claim], coulomb_rows: Rows,
                    paired_rows: Rows | None, evaluate: Any,
                    epsilon_rows: Rows | None = None) -> list[str]:
    """The markdown lines of the section; ``evaluate`` is report.evaluate_claims (passed in:
    the claims are defined once, there). ``paired_rows`` are cut to the Coulomb table's runs;
    ``epsilon_rows`` hold one set of samples at several slip speeds."""
    if paired_rows:
        paired_rows = same_runs(paired_rows, coulomb_rows)
    an_c = analyse(coulomb_rows)
    claims_c = evaluate(an_c)
    half_c = _verdicts(evaluate(analyse(half(coulomb_rows))))
    paired = evaluate(analyse(paired_rows)) if paired_rows else None
    paired_v = _verdicts(paired) if paired else {}
    paired_ours = {c["id"]: c["ours"] for c in paired} if paired else {}
    how = sorted({_how(*_integration(r)) for r in coulomb_rows})
    per_env: dict[str, set[tuple[float, float]]] = {}
    for r in coulomb_rows:
        per_env.setdefault(str(r["env"]), set()).add((float(r["omega"]), float(r["alpha"])))
    ranges: dict[str, list[str]] = {}
    for env in sorted(per_env):
        rows_e = [r for r in coulomb_rows if str(r["env"]) == env]
        label = f"{len(per_env[env])} samples, omega {_range(rows_e, 'omega')} rad/s"
        ranges.setdefault(label, []).append(env)
    sampling = "; ".join(f"({', '.join(envs)}) {label}" for label, envs in ranges.items())
    lines = ["## Coulomb friction: does the qualitative picture hold?", "",
             "Sec III of the paper: \"although the quantitative properties of gait performance "
             "change if Coulomb friction is considered, we have empirically confirmed that the "
             "qualitative properties do not change\" (no data shown). Mehta et al. (T-RO 2008) "
             "found serpentine gait parameters \"very dependant on the frictional model if "
             "minimum power expenditure is desired\". Here every sec V.D claim is evaluated "
             "on a Coulomb table (`--friction coulomb`: mu p sgn(v) along and across each link, "
             "the epsilon -> 0 limit of the regularised mu p tanh(v/epsilon), the "
             "environments' numbers read as friction coefficients; docs/model.md) beside the "
             "viscous study.", "",
             f"Coulomb tables: {len(coulomb_rows)} rows, {_count(coulomb_rows)} ok; "
             f"(omega, alpha) samples per gait, omega log-uniform: {sampling}; integrated by "
             f"{', '.join(how)} (docs/model.md, \"The epsilon -> 0 limit\"). They are smaller "
             "than the paper's study: a Coulomb run solves a small QP at every step (the "
             "set-valued law) or steps at the regularised law's stiffness epsilon m / "
             "(mu_y p) (RK4), and the omega ranges, which start above the paper's 0.01 rad/s, "
             "are those of the earlier regularised tables.", ""]
    if paired_rows:
        lines += [f"Viscous on the same samples: {len(paired_rows)} rows, "
                  f"{_count(paired_rows)} ok (the same draws, so the law is the only "
                  "difference between its column and the Coulomb column).", ""]
    lines += ["Median ratios over the shared runs, Coulomb / viscous: energy E_total "
              + (_median_ratio(coulomb_rows, paired_rows, "E_total") if paired_rows else "-")
              + "; speed " + (_median_ratio(coulomb_rows, paired_rows, "speed")
                              if paired_rows else "-")
              + ". Median pitch share E_pitch/E_total: Coulomb " + _pitch_share(coulomb_rows)
              + (", viscous (same samples) " + _pitch_share(paired_rows) if paired_rows
                 else "") + ".", "",
              *DISCUSSION, "",
              "| claim | viscous, full study | viscous, Coulomb's samples | Coulomb | "
              "verdict: viscous full / same samples / Coulomb | Coulomb on half its samples |",
              "|---|---|---|---|---|---|"]
    same = changed = 0
    for v, c in zip(viscous_claims, claims_c, strict=True):
        pv = paired_v.get(c["id"], "-")
        lines.append(f"| {c['claim']} | {v['ours']} | {paired_ours.get(c['id'], '-')} | "
                     f"{c['ours']} | {v['verdict']} / {pv} / **{c['verdict']}** | "
                     f"{half_c.get(c['id'], '-')} |")
        ref = pv if paired_rows else v["verdict"]
        if "no data" not in (ref, c["verdict"]):
            same += ref == c["verdict"]
            changed += ref != c["verdict"]
    lines += picture_lines(analyse(paired_rows) if paired_rows else analyse(coulomb_rows),
                           an_c, "viscous on the same samples" if paired_rows else "-")
    with_data = [c for c in claims_c if c["verdict"] != "no data"]
    stable = sum(half_c.get(c["id"]) == c["verdict"] for c in with_data)
    held = sum(c["verdict"] == "holds" for c in claims_c)
    lines += ["", f"Under Coulomb friction {held} of {len(claims_c)} claims hold. Against the "
              f"viscous law on the same samples, {same} verdicts are the same and {changed} "
              "change (claims without data on either side left out). Resolution: "
              f"{stable} of the {len(with_data)} Coulomb verdicts with data are the same on "
              "half the samples as on all of them; a verdict that changes between the two is "
              "not resolved by this table.", ""]
    if epsilon_rows:
        lines += epsilon_lines(epsilon_rows, evaluate)
    return lines
