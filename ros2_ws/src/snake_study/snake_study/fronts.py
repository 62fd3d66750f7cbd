"""Sec V.D analysis of a sweep table: per gait/env Pareto fronts, crossings, winners, plots.

``analyse`` returns plain JSON-able dicts (the figures are drawn by plots.plot_all).
Environments and their (c_xo, c_yo) come from the table itself.
"""

from __future__ import annotations

import math
import os
from collections import Counter
from collections.abc import Iterable, Mapping, Sequence
from typing import Any

import numpy as np
from snake_model.spec import GAIT_TABLE, SHORT

from snake_study.pareto import efficiency_gain, front_crossings, front_winners
from snake_study.pareto import pareto_front as _pareto_front

LABEL = SHORT  # "sidewinding" -> "SW"
GAIT_OF = {v: k for k, v in LABEL.items()}
NAME = {g.short: g.title for g in GAIT_TABLE.values()}  # "SW" -> "sidewinding"
PAIRS = (("LU", "SW"), ("SL", "SW"), ("LU", "SL"))
FIELDS = ("speed", "efficiency", "E_pitch", "E_total", "omega", "alpha")

Rows = list[dict[str, Any]]


def _num(text: str) -> Any:
    try:
        return float(text)
    except ValueError:
        return text


REQUIRED = ("gait", "env", "c_xo", "c_yo", "status", *FIELDS)


def engine_of(row: Mapping[str, Any]) -> str:
    """The engine of a sweep row: its ``engine`` cell, planar where the table has none."""
    value = row.get("engine")
    return value if isinstance(value, str) and value else "planar"


def load_table(path: str | os.PathLike[str], engine: str | None = None) -> Rows:
    """Sweep rows (sweep.read_table) with numeric columns as floats (empty cells NaN): those
    of ``engine`` (planar or mujoco), or, with None, of the one engine the table holds."""
    from snake_study.sweep_table import TableError, read_table
    raw = read_table(path, REQUIRED)
    lines = [(i, {k: (math.nan if v == "" else _num(v)) for k, v in r.items()}, r)
             for i, r in enumerate(raw, start=2)]  # (line, row, its text)
    engines = sorted({engine_of(r) for _, r, _ in lines})
    if engine is None and len(engines) > 1:
        raise TableError(f"{path}: rows of engines {', '.join(engines)}: choose one (--engine)")
    if engine is not None:
        lines = [x for x in lines if engine_of(x[1]) == engine]
        if not lines:
            raise TableError(f"{path}: no rows of engine {engine} (it has {', '.join(engines)})")
    rows = [r for _, r, _ in lines]
    from snake_model.spec import GAITS
    seen: dict[str, int] = {}
    for i, r, text in lines:
        if not (isinstance(r["c_xo"], float) and isinstance(r["c_yo"], float)):
            raise TableError(f"{path}: line {i}: c_xo and c_yo must be numbers")
        if r["gait"] not in GAITS:
            raise TableError(f"{path}: line {i}: gait must be one of {', '.join(GAITS)}; "
                             f"got {r['gait']!r}")
        cid = text.get("case_id")
        if cid is not None and str(cid) in seen:  # a row counted twice would weigh twice
            raise TableError(f"{path}: line {i}: case_id {cid} already on line "
                             f"{seen[str(cid)]}")
        if cid is not None:
            seen[str(cid)] = i
    return rows


def environments_of(rows: Rows) -> dict[str, tuple[float, float]]:
    """env -> (c_xo, c_yo), as the table gives them."""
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
        f["E_pitch_ratio"] = f["E_pitch"] / f["E_total"]
    return f


def spearman(x: np.ndarray, y: np.ndarray) -> float:
    """Spearman rank correlation (scipy.stats.spearmanr) over the finite pairs; NaN with fewer
    than 3 of them or a constant side."""
    from scipy.stats import spearmanr

    ok = np.isfinite(x) & np.isfinite(y)
    if ok.sum() < 3 or np.ptp(x[ok]) == 0 or np.ptp(y[ok]) == 0:
        return math.nan
    return float(spearmanr(x[ok], y[ok]).statistic)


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
    envs, pts = environments_of(rows), points(rows)
    n_rows = Counter(str(r["env"]) for r in rows)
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
            "n_rows": n_rows[env],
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
            env: {"spearman_speed": spearman(fr[g]["speed"], fr[g]["E_pitch_ratio"]),
                  "median_ratio": float(np.nanmedian(fr[g]["E_pitch_ratio"]))}
            for env, fr in fronts.items() if g in fr and fr[g]["speed"].size}
    return res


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
