"""The optimisation report (docs/optimization.md and its figures), generated from the tables:
hypervolumes of optimised and random fronts per gait and environment, and the lifting
patterns found against the paper's criteria. Every number is computed here from the rows.

Usage: python -m snake_gait_controller.study.optimize_report OUT.md FIGDIR TABLE.csv [...]
"""

from __future__ import annotations

import argparse
import math
import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
from snake_sim.spec import GAITS

from snake_gait_controller.study.fronts import load_table
from snake_gait_controller.study.hypervolume import REF_MARGIN, hypervolume, log_points
from snake_gait_controller.study.pareto import _log_eval, pareto_front

Rows = list[dict[str, Any]]
LABEL = {"lateral_undulation": "LU", "sidewinding": "SW", "sinus_lifting": "SL",
         "pattern": "patterns"}
COLOR = {"optuna": "tab:red", "hybrid": "tab:green", "pymoo": "tab:purple", "random": "0.55"}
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


def _ok(rows: Rows) -> Rows:
    return [r for r in rows if r.get("status") == "ok"
            and float(r["speed"]) > 0 and float(r["efficiency"]) > 0]


def log_front(rows: Rows) -> np.ndarray:
    """(k, 2) log10 (speed, efficiency) of the Pareto front of the rows that ran ok."""
    ok = _ok(rows)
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
        base, src = (rnd, "random fronts") if _ok(rnd) else (paper, "paper-criteria fronts")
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


def _fmt_hv(values: Sequence[float]) -> str:
    if not values:
        return "-"
    if len(values) == 1:
        return f"{values[0]:.3f}"
    return f"{np.median(values):.3f} [{min(values):.3f}, {max(values):.3f}]"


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
        lifting = [r for r in _ok(pat) if _lifts(r)]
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


def _lifts(r: Mapping[str, Any]) -> bool:
    return bool(_pattern_of(r).lifts_any(float(r["T"]), int(r["links"]), str(r["end_links"])))


def _on_front(r: Mapping[str, Any], front: np.ndarray) -> bool:
    p = (math.log10(r["speed"]), math.log10(r["efficiency"]))
    return bool(np.any(np.all(np.isclose(front, p, rtol=0, atol=1e-12), axis=1)))


# --------------------------------------------------------------------------- figures


def _pyplot() -> Any:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _step(ax: Any, f: np.ndarray, **kw: Any) -> None:
    if f.size:
        ax.plot(10 ** f[:, 0], 10 ** f[:, 1], marker=".", **kw)


def plot_fronts(rows: Rows, hv: list[dict], out: Path) -> str:
    """One panel per (env, gait): random fronts (full and at the budget) and optimised ones."""
    plt = _pyplot()
    g = groups(rows)
    n = max(1, len(hv))
    ncols = min(3, n)
    nrows = math.ceil(n / ncols)
    fig, axes = plt.subplots(nrows, ncols, figsize=(4.2 * ncols, 3.4 * nrows), squeeze=False)
    for ax, h in zip(axes.ravel(), hv, strict=False):
        env, gait = h["env"], h["gait"]
        for (e, s, m, seed), v in g.items():
            if (e, s) != (env, gait):
                continue
            if m == "random":
                _step(ax, log_front(v), color="0.7", ls="-", lw=1.2,
                      label=f"random {len(v)}")
                _step(ax, log_front(v[:h["budget"]]), color="0.35", ls=":", lw=1,
                      label=f"random {min(len(v), h['budget'])}")
            else:
                _step(ax, log_front(v), color=COLOR.get(m, "k"), lw=1,
                      label=f"{m} {len(v)} (seed {seed})")
        ax.set(xscale="log", yscale="log", xlabel="speed [m/s]", ylabel="efficiency [m/J]",
               title=f"({env}) {LABEL[gait]}")
        ax.grid(True, lw=0.3)
        ax.legend(fontsize=6)
    for ax in axes.ravel()[len(hv):]:
        ax.axis("off")
    return _save(fig, out / "opt_fronts.png")


def plot_patterns(rows: Rows, pt: list[dict], out: Path) -> str:
    """Per environment: the patterns' front against the paper's SW and SL fronts."""
    plt = _pyplot()
    n = max(1, len(pt))
    ncols = min(4, n)
    fig, axes = plt.subplots(math.ceil(n / ncols), ncols, figsize=(4.0 * ncols, 3.3 *
                             math.ceil(n / ncols)), squeeze=False)
    for ax, p in zip(axes.ravel(), pt, strict=False):
        env = p["env"]
        for gait, col in (("sidewinding", "tab:red"), ("sinus_lifting", "tab:green")):
            _step(ax, log_front([r for r in rows if r["env"] == env and r["gait"] == gait
                                 and r["pattern"] == "paper"]), color=col, lw=1,
                  label=f"paper {LABEL[gait]}")
        _step(ax, log_front([r for r in _ok(rows) if r["env"] == env
                             and r["search"] == "pattern" and _lifts(r)]),
              color="k", lw=1.5, label="lifting patterns")
        for v, _ in p["gains"]:
            ax.axvline(v, color="0.6", lw=0.6, ls="--")
        ax.set(xscale="log", yscale="log", xlabel="speed [m/s]", ylabel="efficiency [m/J]",
               title=f"({env})")
        ax.grid(True, lw=0.3)
        ax.legend(fontsize=6)
    for ax in axes.ravel()[len(pt):]:
        ax.axis("off")
    return _save(fig, out / "opt_patterns.png")


def _pattern_of(r: Mapping[str, Any]) -> Any:
    from snake_gait_controller.lifting_patterns import LiftingPattern

    return LiftingPattern(float(r["k_phi"]), r["gait"] == "sidewinding", float(r["phase"]),
                          int(r["windows"]))


def plot_best_pattern(r: Mapping[str, Any], out_png: Path) -> str:
    """Grounded (dark) and lifted links over one period, and a Fig. 11-style snapshot of
    one simulated period (grounded links solid, lifted dashed, CM path 'x')."""
    from snake_sim.kinematics import joint_positions, link_angles

    from snake_gait_controller.lifting_patterns import PatternCase
    from snake_gait_controller.result import center_of_mass_of_state
    from snake_gait_controller.simulation import simulate

    plt = _pyplot()
    pattern, n = _pattern_of(r), int(r["links"])
    psi = np.linspace(0.0, 2 * math.pi, 361)
    img = np.array([pattern.mask(p, float(r["alpha"]), float(r["T"]), n, r["end_links"])
                    for p in psi])
    case = PatternCase(r["gait"], float(r["alpha"]), float(r["omega"]), float(r["c_xo"]),
                       float(r["c_yo"]), T=float(r["T"]), links=n, periods=1.0,
                       end_links=r["end_links"], k_phi=float(r["k_phi"]),
                       phase=float(r["phase"]), windows=int(r["windows"]))
    res = simulate(case, record=True)
    fig, (am, ax) = plt.subplots(1, 2, figsize=(10.5, 3.8),
                                 gridspec_kw={"width_ratios": [1.0, 1.5]})
    am.imshow(img.T, aspect="auto", origin="lower", cmap="Greys", interpolation="nearest",
              extent=(0.0, 2 * math.pi, 0.5, n + 0.5))
    am.set(xlabel="bending phase psi [rad]", ylabel="link (1 = head)",
           title="grounded (dark) / lifted, one period")
    t, q, masks = res.series["t"], res.series["q"], res.series["mask"]
    cmap = plt.get_cmap("viridis")
    for j, k in enumerate(np.linspace(0, t.size - 1, 5).astype(int)):
        theta = link_angles(q[k, 2], q[k, 3:])
        x, y = joint_positions(q[k, 0], q[k, 1], theta, case.robot.l)
        c = cmap(0.85 * j / 4)
        for i in range(n):
            ax.plot(x[i:i + 2], y[i:i + 2], "-" if masks[k][i] else "--", color=c, lw=2)
        ax.plot(x[0], y[0], "o", color=c, ms=4)
    cm = np.array([center_of_mass_of_state(qk, case.robot)
                   for qk in q[::max(1, t.size // 40)]])
    ax.plot(cm[:, 0], cm[:, 1], "x", color="k", ms=4)
    ax.set_aspect("equal", adjustable="datalim")
    ax.set(xlabel="x [m]", ylabel="y [m]", title=f"{_describe(r)}, env ({r['env']})")
    ax.title.set_fontsize(7)
    ax.grid(True, lw=0.3)
    return _save(fig, out_png)


def _describe(r: Mapping[str, Any]) -> str:
    direction = "on" if r["gait"] == "sidewinding" else "off"
    none = "" if _lifts(r) else " (lifts no link: lateral undulation)"
    phase = float(r["phase"])
    if direction == "off":  # |w| is the same at delta and delta + pi: one rule
        phase = (phase + 0.5 * math.pi) % math.pi - 0.5 * math.pi
    return (f"k_phi {float(r['k_phi']):.3f}, direction {direction}, "
            f"phase {phase:.3f} rad, "
            f"windows {int(r['windows'])}, "
            f"alpha {float(r['alpha']):.3f} rad, omega {float(r['omega']):.3g} rad/s{none}")


def _save(fig: Any, path: Path) -> str:
    plt = _pyplot()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.tight_layout()
    fig.savefig(path, format="png", dpi=110)
    plt.close(fig)
    return str(path)


# --------------------------------------------------------------------------- markdown


def _list_tables(tables: Sequence[str | os.PathLike[str]]) -> str:
    """The tables, those of one folder counted together when there are more than three."""
    by_dir: dict[str, list[str]] = {}
    for t in tables:
        by_dir.setdefault(str(Path(t).parent), []).append(Path(t).name)
    parts = []
    for d, names in by_dir.items():
        if len(names) > 3:
            parts.append(f"{len(names)} tables in `{d}/`")
        else:
            parts += [f"`{d}/{n}`" for n in names]
    return ", ".join(parts)


def write_report(tables: Sequence[str | os.PathLike[str]], out_md: str | os.PathLike[str],
                 figdir: str | os.PathLike[str], pictures: bool = True, note: str = "") -> str:
    """Write the markdown report and its figures; returns the markdown text."""
    rows = load(tables)
    refs = reference_points(rows)
    hv = hv_table(rows, refs)
    pt = pattern_table(rows, refs)
    figs = Path(figdir)
    md_dir = Path(out_md).resolve().parent
    rel = os.path.relpath(figs.resolve(), md_dir)
    L = ["# Beyond the paper: fronts by multi-objective search, and lifting patterns", "",
         "Generated by `make optimize` (`snake_gait_controller.study.optimize_report`) from the "
         "tables; every number below is computed from them.", "",
         "Tables: " + _list_tables(tables) + f" ({len(rows)} rows).", "",
         *([f"**Note.** {note}", ""] if note else []),
         "## Reference points", "",
         f"Hypervolume (HV) is the area dominated by a front in (log10 speed, log10 "
         f"efficiency), both maximised, above one reference point per environment: "
         f"{REF_MARGIN} decades below the lowest speed and the lowest efficiency on the "
         "fronts of the three gaits under random sampling (the paper's method).", "",
         "| env | c_xo, c_yo [s/m] | reference (log10 m/s, log10 m/J) | from |",
         "|---|---|---|---|"]
    for env, (ref, src) in refs.items():
        r0 = next(r for r in rows if r["env"] == env)
        L.append(f"| ({env}) | {r0['c_xo']:g}, {r0['c_yo']:g} | ({ref[0]:.3f}, {ref[1]:.3f}) "
                 f"| {src} |")
    methods = sorted({m for h in hv for m in h["methods"]})
    L += ["", "## Optimiser against random sampling", "",
          "Random N: the paper's sampling, N samples. Random at the budget: the same table "
          "cut into disjoint blocks of the optimiser's budget (rows in case_id order), "
          "median [min, max] over the "
          "blocks. Optimisers: median [min, max] over seeds. Goal: optimiser >= random N.", "",
          "| env | gait | random N | HV random N | budget | HV random at budget | "
          + " | ".join(f"HV {m}" for m in methods) + " | goal met by |",
          "|---|---|---|---|---|---|" + "---|" * len(methods) + "---|"]
    for h in hv:
        met = [m for m in methods if h["methods"].get(m)
               and np.median(h["methods"][m]) >= h["hv_random"]]
        L.append(f"| ({h['env']}) | {LABEL[h['gait']]} | {h['n_random']} | "
                 f"{h['hv_random']:.3f} | {h['budget']} | {_fmt_hv(h['hv_random_budget'])} | "
                 + " | ".join(_fmt_hv(h["methods"].get(m, [])) for m in methods)
                 + f" | {', '.join(met) or 'none'} |")
    if hv:
        L += ["", f"![fronts]({rel}/{Path(plot_fronts(rows, hv, figs)).name})"]
    if pt:
        L += ["", "## Lifting patterns against the paper's criteria", "",
              "The family (`lifting_patterns.py`) grounds link i when the lifting wave "
              "w_j = A sin(m (psi - beta j) + delta) passes |w_{i-1}|, |w_i| < k_phi A, and, "
              "with the direction test on, w_{i-1} < w_i. m = 1, delta = 0 is the paper's "
              "rule; without the direction test, delta and delta + pi are the same rule (the "
              "phases below are reduced to [-pi/2, pi/2)). A pattern that cannot stand at some "
              "phase of the period is a row with "
              "status infeasible. The paper's fronts use every paper-criteria row of the "
              "environment (random and optimised).", "",
              "Columns: trials; infeasible (pre-screen or engine); feasible patterns that lift "
              "some link; HV of their front (the *lifting patterns*, compared below); HV of "
              "every feasible pattern, including those that lift no link (k_phi = 1 without "
              "the direction test grounds every link: lateral undulation); the paper's fronts; "
              "whether the lifting patterns' front beats the paper's SW+SL front, and the "
              "paper's front of all three gaits.", "",
              "| env | trials | infeasible | lifting, ok | HV lifting patterns | HV all patterns "
              "| HV SW | HV SL | HV SW+SL | HV LU | HV all three | beats SW+SL | "
              "beats all three |",
              "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
        for p in pt:
            L.append(f"| ({p['env']}) | {p['n']} | {p['infeasible']} | {p['lifting']} | "
                     f"{p['hv_patterns']:.3f} | {p['hv_patterns_all']:.3f} | "
                     f"{p['hv_sw']:.3f} | {p['hv_sl']:.3f} | "
                     f"{p['hv_paper']:.3f} | {p['hv_lu']:.3f} | {p['hv_all']:.3f} | "
                     f"{'yes' if p['hv_patterns'] > p['hv_paper'] else 'no'} | "
                     f"{'yes' if p['hv_patterns'] > p['hv_all'] else 'no'} |")
        L += ["", "Efficiency of the lifting patterns' front over the better paper front (SW or "
              "SL) at three speeds: the 25, 50 and 75 % points of their common log-speed range "
              "(log-log interpolation, as in docs/results.md).", "",
              "| env | speed [m/s] | gain | nearest pattern on the front |", "|---|---|---|---|"]
        for p in pt:
            for (v, gain), r in zip(p["gains"], p["best"], strict=True):
                L.append(f"| ({p['env']}) | {v:.3g} | {gain:.3f} | {_describe(r)} |")
        L += ["", f"![patterns]({rel}/{Path(plot_patterns(rows, pt, figs)).name})"]
        if pictures:
            L += ["", "### The best patterns", "",
                  "The pattern on each environment's front nearest the middle speed: grounded "
                  "links over one period, and one simulated period (Fig. 11 style).", ""]
            for p in pt:
                if len(p["best"]) > 1:
                    png = plot_best_pattern(p["best"][1], figs / f"opt_pattern_{p['env']}.png")
                    L += [f"![pattern ({p['env']})]({rel}/{Path(png).name})", ""]
    text = "\n".join(L) + "\n"
    Path(out_md).parent.mkdir(parents=True, exist_ok=True)
    Path(out_md).write_text(text, encoding="utf-8")
    return text


def main(argv: Sequence[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="optimize_report", description=__doc__)
    ap.add_argument("out_md")
    ap.add_argument("figdir")
    ap.add_argument("tables", nargs="+")
    ap.add_argument("--no-pictures", action="store_true", help="skip the simulated snapshots")
    ap.add_argument("--note", default="", help="a paragraph under the title (provenance)")
    a = ap.parse_args(argv)
    write_report(a.tables, a.out_md, a.figdir, pictures=not a.no_pictures, note=a.note)
    print(f"optimize_report: {a.out_md}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
