"""Hypervolume of a speed-efficiency front in (log10 speed, log10 efficiency), both maximised,
and the reference point of an environment."""

from __future__ import annotations

import numpy as np

from snake_study.pareto import pareto_front

REF_MARGIN = 0.1  # decades below the worst front point, so every front point counts
# the largest speed [m/s] and efficiency [m/J] a table row may claim: a 0.5 m snake on viscous
# friction moves at mm/s to m/s; a larger value (1e308 in an edited table) is no result
PLAUSIBLE = (1e3, 1e6)


def plausible(speed: float, efficiency: float) -> bool:
    """Whether a row's (speed, efficiency) can be a result: both in (0, PLAUSIBLE]."""
    return bool(0 < speed <= PLAUSIBLE[0] and 0 < efficiency <= PLAUSIBLE[1])


def log_points(speed: np.ndarray, efficiency: np.ndarray) -> np.ndarray:
    """(k, 2) array of (log10 speed, log10 efficiency) over the plausible points."""
    s = np.asarray(speed, dtype=float).ravel()
    e = np.asarray(efficiency, dtype=float).ravel()
    ok = (s > 0) & (e > 0) & (s <= PLAUSIBLE[0]) & (e <= PLAUSIBLE[1])  # NaN: False
    return np.column_stack((np.log10(s[ok]), np.log10(e[ok])))


def hypervolume(points: np.ndarray, ref: tuple[float, float]) -> float:
    """Area dominated by ``points`` (k, 2) and dominating ``ref``, both coordinates maximised.

    Points that do not strictly dominate ``ref`` add nothing. Exact: the union of the
    rectangles [ref, point] by a sweep over the non-dominated points.
    """
    p = np.asarray(points, dtype=float).reshape(-1, 2)
    p = p[np.all(np.isfinite(p), axis=1) & (p[:, 0] > ref[0]) & (p[:, 1] > ref[1])]
    if p.size == 0:
        return 0.0
    front = p[pareto_front(p[:, 0], p[:, 1])]  # x ascending, y descending
    x = np.concatenate(([ref[0]], front[:, 0]))
    return float(np.sum((x[1:] - x[:-1]) * (front[:, 1] - ref[1])))


def reference_point(fronts: list[np.ndarray], margin: float = REF_MARGIN) -> tuple[float, float]:
    """One environment's reference: ``margin`` decades below the lowest log speed and the
    lowest log efficiency over the union of the given fronts' points (each (k, 2))."""
    pts = np.concatenate([np.asarray(f, dtype=float).reshape(-1, 2) for f in fronts])
    if pts.size == 0:
        raise ValueError("reference_point: no front points")
    lo = pts.min(axis=0)
    return float(lo[0] - margin), float(lo[1] - margin)
