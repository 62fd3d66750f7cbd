"""Sec V.D analysis of a sweep table: per gait/env Pareto fronts, crossings, winners, plots.

``analyse`` returns plain JSON-able dicts; ``plot_all`` draws Figs 12, 13, 14 and 17 with
matplotlib's Agg backend. Environments and their (c_xo, c_yo) come from the table itself.
"""

from __future__ import annotations

import csv
import math
import os
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from snake_gait_controller.pareto import efficiency_gain, front_crossings, front_winners
from snake_gait_controller.pareto import pareto_front as _pareto_front

LABEL = {"lateral_undulation": "LU", "sidewinding": "SW", "sinus_lifting": "SL"}
GAIT_OF = {v: k for k, v in LABEL.items()}
NAME = {"LU": "lateral undulation", "SW": "sidewinding", "SL": "sinus-lifting"}
# Fig. 12 caption: blue crosses LU, green asterisks SL, red circles SW
STYLE = {"LU": ("tab:blue", "x"), "SL": ("tab:green", "*"), "SW": ("tab:red", "o")}
PAIRS = (("LU", "SW"), ("SL", "SW"), ("LU", "SL"))
FIELDS = ("speed", "efficiency", "E_pitch", "E_total", "omega", "alpha")

Rows = list[dict[str, Any]]


def _num(text: str) -> Any:
    try:
        return float(text)
    except ValueError:
        return text


def load_table(path: str | os.PathLike[str]) -> Rows:
    """Sweep rows with numeric columns as floats (empty cells become NaN)."""
    with open(path, newline="", encoding="utf-8") as f:
        return [{k: (math.nan if v == "" else _num(v)) for k, v in r.items()}
                for r in csv.DictReader(f)]


def _envs(rows: Rows) -> dict[str, tuple[float, float]]:
    envs = {str(r["env"]): (float(r["c_xo"]), float(r["c_yo"])) for r in rows}
    return dict(sorted(envs.items()))


def points(rows: Rows) -> dict[str, dict[str, dict[str, np.ndarray]]]:
    """env -> gait label -> field arrays, over rows with status ok and speed, efficiency > 0."""
    out: dict[str, dict[str, dict[str, list[float]]]] = {}
    for r in rows:
        try:
            s, e = float(r["speed"]), float(r["efficiency"])
        except (TypeError, ValueError):
            continue
        if r.get("status") != "ok" or not (s > 0 and e > 0 and math.isfinite(s * e)):
            continue
        lab = LABEL.get(str(r["gait"]), str(r["gait"]))
        cols = out.setdefault(str(r["env"]), {}).setdefault(lab, {k: [] for k in FIELDS})
        for k in FIELDS:
            cols[k].append(float(r.get(k, math.nan)))
    return {env: {g: {k: np.asarray(v) for k, v in d.items()} for g, d in sorted(gd.items())}
            for env, gd in sorted(out.items())}


def front_of(pts: Mapping[str, np.ndarray]) -> dict[str, np.ndarray]:
    """The Pareto-optimal subset of one gait/env point set, speed ascending, with E ratio."""
    i = _pareto_front(pts["speed"], pts["efficiency"])
    f = {k: np.asarray(v)[i] for k, v in pts.items()}
    with np.errstate(divide="ignore", invalid="ignore"):
        f["pitch_ratio"] = f["E_pitch"] / f["E_total"]
    return f


def _ranks(a: np.ndarray) -> np.ndarray:
    """Ranks with ties averaged."""
    r = np.empty(a.size)
    r[np.argsort(a, kind="stable")] = np.arange(a.size)
    _, inv = np.unique(a, return_inverse=True)
    return (np.bincount(inv, r) / np.bincount(inv))[inv]


def spearman(x: np.ndarray, y: np.ndarray) -> float:
    """Rank correlation (NaN with fewer than 3 finite pairs)."""
    ok = np.isfinite(x) & np.isfinite(y)
    if ok.sum() < 3:
        return math.nan
    rx, ry = _ranks(x[ok]), _ranks(y[ok])
    if rx.std() == 0 or ry.std() == 0:
        return math.nan
    return float(np.corrcoef(rx, ry)[0, 1])


def _coverage(bands: Sequence[tuple[float, float, str]]) -> dict[str, float]:
    """Decades of speed won by each gait along the envelope."""
    cov: dict[str, float] = {}
    for lo, hi, w in bands:
        cov[w] = cov.get(w, 0.0) + math.log10(hi / lo)
    return cov


def doubling_pairs(envs: Mapping[str, tuple[float, float]]) -> list[tuple[str, str]]:
    """(lo, hi) env pairs with the same c_xo and c_yo doubled (e->g, f->h for the presets)."""
    return [(a, b) for a, (xa, ya) in envs.items() for b, (xb, yb) in envs.items()
            if math.isclose(xa, xb) and math.isclose(yb, 2 * ya)]


MIN_BAND_DECADES = 0.02  # bands narrower than this (5 % in speed) are noise between fronts


def _clip(bands: Sequence[tuple[float, float, str]], lo: float,
          hi: float) -> list[tuple[float, float, str]]:
    """The bands within [lo, hi] (the speeds every gait's front reaches)."""
    return [(max(a, lo), min(b, hi), w) for a, b, w in bands if min(b, hi) > max(a, lo)]


def merge_bands(bands: Sequence[tuple[float, float, str]],
                min_decades: float = MIN_BAND_DECADES) -> list[tuple[float, float, str]]:
    """Adjacent bands with the same winner as one (across gaps where no front is defined);
    an inner band narrower than ``min_decades`` of speed, where two fronts interleave at the
    resolution of the samples, goes to its neighbours."""
    def merged(items: Sequence[tuple[float, float, str]]) -> list[tuple[float, float, str]]:
        out: list[tuple[float, float, str]] = []
        for lo, hi, w in items:
            if out and out[-1][2] == w:
                out[-1] = (out[-1][0], hi, w)
            else:
                out.append((lo, hi, w))
        return out

    out = merged(bands)
    while len(out) > 2:
        widths = [math.log10(hi / lo) for lo, hi, _ in out[1:-1]]
        k = int(np.argmin(widths))
        if widths[k] >= min_decades:
            break
        lo, hi, _ = out[k + 1]
        out = merged([*out[:k + 1], (lo, hi, out[k][2]), *out[k + 2:]])
    return out


def _lists(f: Mapping[str, np.ndarray]) -> dict[str, list[float]]:
    return {k: [float(x) for x in v] for k, v in f.items()}


def analyse(rows: Rows) -> dict[str, Any]:
    """Fronts, pairwise crossings, envelope winners, E_pitch trend and c_yo doubling gains."""
    envs, pts = _envs(rows), points(rows)
    res: dict[str, Any] = {"envs": {}, "cyo_doubling": {}, "pitch_trend": {}}
    fronts: dict[str, dict[str, dict[str, np.ndarray]]] = {}
    for env, (c_xo, c_yo) in envs.items():
        fr = {g: front_of(p) for g, p in pts.get(env, {}).items()}
        fronts[env] = fr
        curves = {g: (f["speed"], f["efficiency"]) for g, f in fr.items()}
        cross = {}
        for ga, gb in PAIRS:
            if ga in curves and gb in curves:
                c, b = front_crossings(curves[ga], curves[gb], names=(ga, gb))
                env_bands = merge_bands(front_winners({ga: curves[ga], gb: curves[gb]}))
                cross[f"{ga}-{gb}"] = {
                    "speeds": c.tolist(), "bands": [list(x) for x in b],
                    "envelope": [list(x) for x in env_bands],
                    "switches": [x[0] for x in env_bands[1:]],
                }
        winners = front_winners(curves)
        cov = _coverage(winners)
        common = _coverage(_clip(winners, max((c[0][0] for c in curves.values()), default=0.0),
                                 min((c[0][-1] for c in curves.values()), default=0.0)))
        peak = {g: float(f["efficiency"].max()) for g, f in fr.items()}
        res["envs"][env] = {
            "c_xo": c_xo, "c_yo": c_yo,
            "n_points": {g: int(p["speed"].size) for g, p in pts.get(env, {}).items()},
            "n_rows": sum(1 for r in rows if str(r["env"]) == env),
            "fronts": {g: _lists(f) for g, f in fr.items()},
            "crossings": cross,
            "winners": [list(w) for w in winners],
            "coverage_decades": cov,
            "best_coverage": max(cov, key=cov.get) if cov else None,
            "best_common": max(common, key=common.get) if common else None,
            "best_peak": max(peak, key=peak.get) if peak else None,
        }
    for lo, hi in doubling_pairs(envs):
        gains = {}
        for g in sorted(set(fronts[lo]) & set(fronts[hi])):
            a, b = fronts[lo][g], fronts[hi][g]
            gains[g] = efficiency_gain((a["speed"], a["efficiency"]),
                                       (b["speed"], b["efficiency"]))
        res["cyo_doubling"][f"{lo}->{hi}"] = gains
    for g in ("SW", "SL"):
        res["pitch_trend"][g] = {
            env: {"spearman_speed": spearman(fr[g]["speed"], fr[g]["pitch_ratio"]),
                  "median_ratio": float(np.nanmedian(fr[g]["pitch_ratio"]))}
            for env, fr in fronts.items() if g in fr and fr[g]["speed"].size}
    return res


# --------------------------------------------------------------------------- plots


def _grid(n: int, ncols: int, **kw: Any) -> tuple[Any, np.ndarray]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    nrows = max(1, math.ceil(n / ncols))
    fig, ax = plt.subplots(nrows, ncols, squeeze=False, figsize=(4.2 * ncols, 3.2 * nrows), **kw)
    for a in ax.flat[n:]:
        a.set_visible(False)
    return fig, ax


def _save(fig: Any, out_dir: Path, name: str, fmt: str) -> str:
    import matplotlib.pyplot as plt
    from matplotlib.ticker import NullFormatter

    for a in fig.axes:  # log axes spanning less than a decade label their minor ticks: crowded
        for axis in (a.xaxis, a.yaxis):
            if axis.get_scale() == "log":
                axis.set_minor_formatter(NullFormatter())
    out_dir.mkdir(parents=True, exist_ok=True)
    path = out_dir / f"{name}.{fmt}"
    fig.tight_layout()
    fig.savefig(path, format=fmt, dpi=120)
    plt.close(fig)
    return str(path)


def _panel_title(ax: Any, env: str, envs: Mapping[str, tuple[float, float]]) -> None:
    x, y = envs[env]
    ax.set_title(f"({env}) c_xo={x:g}, c_yo={y:g}", fontsize=9)


def _marker(ax: Any, g: str, s: np.ndarray, e: np.ndarray, line: bool, **kw: Any) -> None:
    color, m = STYLE.get(g, ("k", "."))
    face = "none" if m == "o" else color
    ax.plot(s, e, ("-" if line else "") + m, color=color, mfc=face, ms=4 if line else 3,
            lw=1, label=g, **kw)


def plot_all(rows: Rows, out_dir: str | os.PathLike[str], fmt: str = "png",
             analysis: Mapping[str, Any] | None = None) -> dict[str, str]:
    """Write fig12 (scatter), fig13 (fronts), fig14 (E_pitch/E_total), fig17 (by gait)."""
    if fmt not in ("png", "svg", "pdf"):
        raise ValueError(f"fmt must be png, svg or pdf; got {fmt!r}")
    out = Path(out_dir)
    envs, pts = _envs(rows), points(rows)
    an = analysis if analysis is not None else analyse(rows)
    paths = {}
    names = list(envs)
    for key, line in (("fig12_scatter", False), ("fig13_fronts", True)):
        fig, ax = _grid(len(names), 2)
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
        paths[key] = _save(fig, out, key, fmt)
    fig, ax = _grid(len(names), 2)
    for a, env in zip(ax.flat, names, strict=False):
        fr = an["envs"][env]["fronts"]
        for g in ("SW", "SL"):
            if g in fr and len(fr[g]["speed"]):
                _marker(a, g, np.asarray(fr[g]["speed"]), np.asarray(fr[g]["pitch_ratio"]), True)
        a.set_xscale("log")
        a.set_ylim(0, 1)
        _panel_title(a, env, envs)
        a.set_xlabel("speed [m/s]")
        a.set_ylabel("E_pitch / E_total")
        if a.has_data():
            a.legend(fontsize=7)
    paths["fig14_pitch_ratio"] = _save(fig, out, "fig14_pitch_ratio", fmt)
    cxos = sorted({x for x, _ in envs.values()})
    gaits = ("LU", "SL", "SW")
    fig, ax = _grid(len(cxos) * len(gaits), len(gaits))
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
    paths["fig17_fronts_by_gait"] = _save(fig, out, "fig17_fronts_by_gait", fmt)
    return paths


def summary_lines(an: Mapping[str, Any]) -> Iterable[str]:
    """Readable per-environment summary of ``analyse`` output."""
    for env, d in an["envs"].items():
        n = ", ".join(f"{g} {k}" for g, k in d["n_points"].items()) or "no ok rows"
        yield f"({env}) c_xo={d['c_xo']:g} c_yo={d['c_yo']:g}: {d['n_rows']} rows ({n} ok)"
        for pair, c in d["crossings"].items():
            sp = ", ".join(f"{v:.3g}" for v in c["speeds"]) or "none"
            bands = "; ".join(f"{lo:.3g}-{hi:.3g} {w}" for lo, hi, w in c["bands"]) or "no overlap"
            yield f"    {pair}: crossings at {sp} m/s | {bands}"
        win = "; ".join(f"{lo:.3g}-{hi:.3g} {w}" for lo, hi, w in d["winners"]) or "-"
        yield f"    most efficient by speed band: {win}"
        yield (f"    most efficient overall: {d['best_coverage']} (widest speed range), "
               f"{d['best_peak']} (highest peak efficiency)")
    for pair, gains in an["cyo_doubling"].items():
        txt = ", ".join(f"{g} x{v['median']:.3g}" for g, v in gains.items()) or "no overlap"
        yield f"c_yo doubling {pair}: median efficiency gain {txt}"
