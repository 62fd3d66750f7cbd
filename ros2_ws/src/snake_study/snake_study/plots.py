"""Every figure of the project (matplotlib, Agg backend), with one save and one set of gait
colours: the study's Figs 12-14 and 17 from a sweep table, and the run plots of recorded bags
(a Fig. 11-style run plot, a speed-efficiency scatter of several runs)."""

from __future__ import annotations

import math
import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
from snake_bags.bag_analysis import Run
from snake_bags.run_figures import joint_state_energy
from snake_model.physics.kinematics import joint_positions, link_angles
from snake_model.spec import GAIT_TABLE

from snake_study.fronts import NAME, Rows, analyse, environments_of, points
from snake_study.pareto import pareto_front

GAIT_COLOR = {g.name: g.colour for g in GAIT_TABLE.values()}
# Fig. 12 caption: blue crosses LU, green asterisks SL, red circles SW
MARKER = {"LU": "x", "SL": "*", "SW": "o"}
STYLE = {g.short: (g.colour, MARKER[g.short]) for g in GAIT_TABLE.values()}
FORMATS = ("png", "svg", "pdf")


def pyplot() -> Any:
    """matplotlib.pyplot on the Agg backend (no display needed)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def save(fig: Any, path: str | os.PathLike[str], fmt: str = "png") -> str:
    """Write and close ``fig``; returns the path. Log axes get minor ticks at 2 and 5 times a
    power of ten only, without labels."""
    from matplotlib.ticker import LogLocator, NullFormatter

    if fmt not in FORMATS:
        raise ValueError(f"fmt must be one of {', '.join(FORMATS)}; got {fmt!r}")
    for a in fig.axes:  # log axes spanning less than a decade label their minor ticks: crowded
        for axis in (a.xaxis, a.yaxis):
            if axis.get_scale() == "log":
                # eight minor ticks a decade on 30 panels are a third of the figures' time
                axis.set_minor_locator(LogLocator(subs=(2.0, 5.0)))
                axis.set_minor_formatter(NullFormatter())
    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.tight_layout()
    fig.savefig(out, format=fmt, dpi=120)
    pyplot().close(fig)
    return str(out)


# --------------------------------------------------------------------------- study (Figs 12-17)


def grid(n: int, ncols: int, **kw: Any) -> tuple[Any, np.ndarray]:
    plt = pyplot()
    nrows = max(1, math.ceil(n / ncols))
    fig, ax = plt.subplots(nrows, ncols, squeeze=False, figsize=(4.2 * ncols, 3.2 * nrows), **kw)
    for a in ax.flat[n:]:
        a.set_visible(False)
    return fig, ax


def _panel_title(ax: Any, env: str, envs: Mapping[str, tuple[float, float]]) -> None:
    x, y = envs[env]
    ax.set_title(f"({env}) c_xo={x:g}, c_yo={y:g}", fontsize=9)


def _marker(ax: Any, g: str, s: np.ndarray, e: np.ndarray, line: bool, **kw: Any) -> None:
    color, m = STYLE.get(g, ("k", "."))
    face = "none" if m == "o" else color
    ax.plot(s, e, ("-" if line else "") + m, color=color, mfc=face, ms=4 if line else 3,
            lw=1, label=g, **kw)


def plot_all(rows: Rows, out_dir: str | os.PathLike[str], fmt: str = "png",
             analysis: Mapping[str, Any] | None = None, suffix: str = "") -> dict[str, str]:
    """Write fig12 (scatter), fig13 (fronts), fig14 (E_pitch/E_total), fig17 (by gait);
    ``suffix`` is added to each name (e.g. "_motor" for the same runs under another reading)."""
    if fmt not in FORMATS:
        raise ValueError(f"fmt must be one of {', '.join(FORMATS)}; got {fmt!r}")
    out = Path(out_dir)
    envs, pts = environments_of(rows), points(rows)
    an = analysis if analysis is not None else analyse(rows)
    paths = {}
    names = list(envs)
    for key, line in (("fig12_scatter", False), ("fig13_fronts", True)):
        fig, ax = grid(len(names), 2)
        for a, env in zip(ax.flat, names, strict=False):
            data = an["envs"][env]["fronts"] if line else pts.get(env, {})
            for g in ("LU", "SL", "SW"):
                if g in data and len(data[g]["speed"]):
                    _marker(a, g, np.asarray(data[g]["speed"]),
                            np.asarray(data[g]["efficiency"]), line)
            a.set_xscale("log")
            a.set_yscale("log")
            _panel_title(a, env, envs)
            a.set_xlabel("speed [m/s]")
            a.set_ylabel("efficiency [m/J]")
            if a.has_data():
                a.legend(fontsize=7)
        paths[key] = save(fig, out / f"{key}{suffix}.{fmt}", fmt)
    fig, ax = grid(len(names), 2)
    for a, env in zip(ax.flat, names, strict=False):
        fr = an["envs"][env]["fronts"]
        for g in ("SW", "SL"):
            if g in fr and len(fr[g]["speed"]):
                _marker(a, g, np.asarray(fr[g]["speed"]), np.asarray(fr[g]["E_pitch_ratio"]),
                        True)
        a.set_xscale("log")
        a.set_ylim(0, 1)
        _panel_title(a, env, envs)
        a.set_xlabel("speed [m/s]")
        a.set_ylabel("E_pitch / E_total")
        if a.has_data():
            a.legend(fontsize=7)
    paths["fig14_pitch_ratio"] = save(fig, out / f"fig14_pitch_ratio{suffix}.{fmt}", fmt)
    cxos = sorted({x for x, _ in envs.values()})
    gaits = ("LU", "SL", "SW")
    fig, ax = grid(len(cxos) * len(gaits), len(gaits))
    for i, cx in enumerate(cxos):
        for j, g in enumerate(gaits):
            a = ax[i, j]
            for env in [e for e, (x, _) in envs.items() if x == cx]:
                f = an["envs"][env]["fronts"].get(g)
                if f and len(f["speed"]):
                    a.loglog(f["speed"], f["efficiency"], "-.", ms=3, lw=1,
                             label=f"({env}) c_yo={envs[env][1]:g}")
            a.set_title(f"{NAME[g]}, c_xo={cx:g}", fontsize=9)
            a.set_xlabel("speed [m/s]")
            a.set_ylabel("efficiency [m/J]")
            if a.has_data():
                a.legend(fontsize=7)
    paths["fig17_fronts_by_gait"] = save(fig, out / f"fig17_fronts_by_gait{suffix}.{fmt}",
                                         fmt)
    return paths



# --------------------------------------------------------------------------- runs (bags)


def snapshot_indices(t: np.ndarray, count: int = 6) -> np.ndarray:
    """Indices of ``count`` samples evenly spread in time, first and last included."""
    if t.size == 0:
        return np.empty(0, dtype=int)
    want = np.linspace(t[0], t[-1], max(1, min(count, t.size)))
    return np.unique(np.clip(np.searchsorted(t, want), 0, t.size - 1))


def _title(run: Run) -> str:
    p = run.params
    parts = [run.gait]
    if p:
        parts.append(f"alpha={p['alpha']:.3g} rad, omega={p['omega']:.3g} rad/s, "
                     f"T={p['t_shape']:.3g}")
    fr = ", ".join(f"{k}={v:g}" if v is not None else f"{k}=unknown"
                   for k, v in (("c_xo", run.c_xo), ("c_yo", run.c_yo)))
    return f"{' | '.join(parts)} | {fr}"


def plot_run(run: Run, out_png: str | os.PathLike[str], snapshots: int = 6) -> str:
    """Fig. 11 style: body snapshots (grounded links solid, lifted dashed) and the CM path
    ('x'), beside the cumulative E_yaw, E_pitch, E_total vs time. Returns the path written."""
    plt = pyplot()
    fig, (ax, ae) = plt.subplots(1, 2, figsize=(11, 4.6),
                                 gridspec_kw={"width_ratios": [1.5, 1.0]})
    idx = snapshot_indices(run.t, snapshots)
    cmap = plt.get_cmap("viridis")
    t0, t1 = (float(run.t[0]), float(run.t[-1])) if run.t.size else (0.0, 1.0)
    norm = plt.Normalize(t0, t1 if t1 > t0 else t0 + 1.0)
    for k in idx:
        if not (np.isfinite(run.x_h[k]) and np.isfinite(run.theta_1[k])):
            continue
        c = cmap(0.85 * norm(run.t[k]))
        theta = link_angles(float(run.theta_1[k]), np.nan_to_num(run.phi[k]))
        x, y = joint_positions(float(run.x_h[k]), float(run.y_h[k]), theta, run.l)
        for i in range(run.n):
            ax.plot(x[i:i + 2], y[i:i + 2], "-" if run.masks[k, i] else "--", color=c, lw=2)
        ax.plot(x[0], y[0], "o", color=c, ms=4)  # head
    if idx.size:
        sm = plt.cm.ScalarMappable(norm=norm, cmap=plt.matplotlib.colors.ListedColormap(
            cmap(np.linspace(0.0, 0.85, 256))))
        cb = fig.colorbar(sm, ax=ax, fraction=0.04, pad=0.02)
        cb.set_label("snapshot time [s] (head: dot)", fontsize=8)
        cb.set_ticks(run.t[idx])
        cb.ax.tick_params(labelsize=7)
    if run.cm_xy.size:
        step = max(1, run.cm_xy.shape[0] // 60)
        ax.plot(run.cm_xy[::step, 0], run.cm_xy[::step, 1], "x", color="k", ms=4, lw=0.8,
                label="CM path")
    ax.plot([], [], "-", color="0.4", label="grounded link")
    ax.plot([], [], "--", color="0.4", label="lifted link")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title(_title(run), fontsize=8)
    ax.legend(fontsize=7, loc="best")
    ax.grid(True, lw=0.3)

    es = run.energy
    if es.t.size:
        ae.plot(es.t, es.e_yaw_total, color="tab:blue", label="E_yaw")
        ae.plot(es.t, es.e_pitch_total, color="tab:orange", label="E_pitch")
        ae.plot(es.t, es.e_total, color="k", label="E_total")
    jy, jp = joint_state_energy(run)
    if jy.size:
        ae.plot(run.t, jy, ":", color="tab:blue", lw=1, label="E_yaw (joint states)")
        ae.plot(run.t, jp, ":", color="tab:orange", lw=1, label="E_pitch (joint states)")
    ae.set_xlabel("time [s]")
    ae.set_ylabel("energy [J]")
    ae.set_title("cumulative energy (eqs 41-42)", fontsize=8)
    ae.grid(True, lw=0.3)
    if ae.has_data():
        ae.legend(fontsize=7)
    return save(fig, out_png, "png")


def _positive(f: Mapping[str, Any], key: str) -> float:
    v = f.get(key)
    try:
        v = float(v)
    except (TypeError, ValueError):
        return math.nan
    return v if math.isfinite(v) and v > 0 else math.nan


def plot_runs_scatter(figures_list: Sequence[Mapping[str, Any]],
                      out_png: str | os.PathLike[str]) -> str:
    """Speed vs efficiency of several runs (log axes, a colour per gait) with the Pareto front
    of each gait. Runs without a positive speed and efficiency are left out."""
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(6, 4.5))
    gaits: dict[str, list[tuple[float, float]]] = {}
    for f in figures_list:
        s, e = _positive(f, "speed"), _positive(f, "efficiency")
        if math.isfinite(s) and math.isfinite(e):
            gaits.setdefault(str(f.get("gait", "unknown")), []).append((s, e))
    for g, pts in sorted(gaits.items()):
        color = GAIT_COLOR.get(g, "tab:gray")
        s, e = np.array(pts).T
        ax.plot(s, e, "o", color=color, ms=5, alpha=0.7, label=g)
        i = pareto_front(s, e)
        ax.plot(s[i], e[i], "-", color=color, lw=1.2,
                label=f"{g} Pareto front" if i.size > 1 else None)
    if gaits:
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.legend(fontsize=7)
    else:
        ax.text(0.5, 0.5, "no run with positive speed and efficiency", ha="center",
                transform=ax.transAxes)
    ax.set_xlabel("speed [m/s]")
    ax.set_ylabel("efficiency [m/J]")
    ax.set_title("recorded runs: speed vs efficiency", fontsize=9)
    ax.grid(True, which="both", lw=0.3)
    return save(fig, out_png, "png")
