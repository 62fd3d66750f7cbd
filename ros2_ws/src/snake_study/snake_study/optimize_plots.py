"""The optimisation report's figures: optimised and random fronts per (env, gait), the lifting
patterns' fronts against the paper's, and one best pattern (its mask over a period and a Fig.
11-style snapshot). Saved through plots.save, in the project's gait colours."""

from __future__ import annotations

import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np
from snake_model.spec import LIFTING

from snake_study.optimize_tables import (
    LABEL,
    Rows,
    describe,
    groups,
    lifts,
    log_front,
    ok_rows,
    pattern_of,
)
from snake_study.plots import GAIT_COLOR, grid, pyplot, save

COLOR = {"optuna": "tab:red", "hybrid": "tab:green", "pymoo": "tab:purple", "random": "0.55"}


def _step(ax: Any, f: np.ndarray, **kw: Any) -> None:
    if f.size:
        ax.plot(10 ** f[:, 0], 10 ** f[:, 1], marker=".", **kw)


def plot_fronts(rows: Rows, hv: list[dict], out: Path) -> str:
    """One panel per (env, gait): random fronts (full and at the budget) and optimised ones."""
    g = groups(rows)
    fig, axes = grid(len(hv), min(3, max(1, len(hv))))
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
    return save(fig, out / "opt_fronts.png")


def plot_patterns(rows: Rows, pt: list[dict], out: Path) -> str:
    """Per environment: the patterns' front against the paper's SW and SL fronts."""
    fig, axes = grid(len(pt), min(4, max(1, len(pt))))
    for ax, p in zip(axes.ravel(), pt, strict=False):
        env = p["env"]
        for gait in LIFTING:
            _step(ax, log_front([r for r in rows if r["env"] == env and r["gait"] == gait
                                 and r["pattern"] == "paper"]), color=GAIT_COLOR[gait], lw=1,
                  label=f"paper {LABEL[gait]}")
        _step(ax, log_front([r for r in ok_rows(rows) if r["env"] == env
                             and r["search"] == "pattern" and lifts(r)]),
              color="k", lw=1.5, label="lifting patterns")
        for v, _ in p["gains"]:
            ax.axvline(v, color="0.6", lw=0.6, ls="--")
        ax.set(xscale="log", yscale="log", xlabel="speed [m/s]", ylabel="efficiency [m/J]",
               title=f"({env})")
        ax.grid(True, lw=0.3)
        ax.legend(fontsize=6)
    return save(fig, out / "opt_patterns.png")


def plot_best_pattern(r: Mapping[str, Any], out_png: Path) -> str:
    """Grounded (dark) and lifted links over one period, and a Fig. 11-style snapshot of
    one simulated period (grounded links solid, lifted dashed, CM path 'x')."""
    from snake_model.engine.case import PatternCase
    from snake_model.engine.result import center_of_mass_of_state
    from snake_model.engine.simulation import simulate
    from snake_model.physics.kinematics import joint_positions, link_angles
    pattern, n = pattern_of(r), int(r["links"])
    psi = np.linspace(0.0, 2 * math.pi, 361)
    img = np.array([pattern.mask(p, float(r["alpha"]), float(r["T"]), n, r["end_links"])
                    for p in psi])
    case = PatternCase(r["gait"], float(r["alpha"]), float(r["omega"]), float(r["c_xo"]),
                       float(r["c_yo"]), T=float(r["T"]), links=n, periods=1.0,
                       end_links=r["end_links"], k_phi=float(r["k_phi"]),
                       phase=float(r["phase"]), windows=int(r["windows"]))
    res = simulate(case, record=True)
    fig, (am, ax) = pyplot().subplots(1, 2, figsize=(10.5, 3.8),
                                 gridspec_kw={"width_ratios": [1.0, 1.5]})
    am.imshow(img.T, aspect="auto", origin="lower", cmap="Greys", interpolation="nearest",
              extent=(0.0, 2 * math.pi, 0.5, n + 0.5))
    am.set(xlabel="bending phase psi [rad]", ylabel="link (1 = head)",
           title="grounded (dark) / lifted, one period")
    t, q, masks = res.series["t"], res.series["q"], res.series["mask"]
    cmap = pyplot().get_cmap("viridis")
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
    ax.set(xlabel="x [m]", ylabel="y [m]", title=f"{describe(r)}, env ({r['env']})")
    ax.title.set_fontsize(7)
    ax.grid(True, lw=0.3)
    return save(fig, out_png)
