"""Pareto fronts of (speed, efficiency) points and comparisons between fronts (pure numpy).

A *front* is a pair ``(speed, efficiency)`` of 1-D arrays with speed strictly ascending, as
returned by ``pareto_front`` (efficiency then falls strictly along it).

Interpolation choice (used by ``front_crossings``, ``front_winners`` and ``efficiency_gain``):
by default (``interp="loglinear"``) a front is the piecewise-linear curve through its points on
log-log axes, i.e. ``log e`` is linear in ``log v`` between neighbouring front points, which is
how the paper draws its fronts (Fig. 13, 17). A front is only defined on ``[v_min, v_max]`` of
its own points; comparisons use the overlap of the two speed ranges and never extrapolate.
Between the merged breakpoints of two fronts the log-difference is linear, so crossings are
found exactly (root of a straight line in log-log space). ``interp="step"`` instead uses the
attainable-efficiency staircase ``e(v) = max{e_i : v_i >= v}``; crossings then lie on front
points.
"""

from __future__ import annotations

from typing import Literal

import numpy as np

Front = tuple[np.ndarray, np.ndarray]
Band = tuple[float, float, str]
Interp = Literal["loglinear", "step"]


def pareto_front(speed: np.ndarray, efficiency: np.ndarray) -> np.ndarray:
    """Indices of the non-dominated points, both objectives maximised, by speed ascending.

    Rows with a non-finite value are excluded. Of exact duplicates only the lowest index is
    kept; a point tying another in one objective and losing in the other is dominated.
    """
    s = np.asarray(speed, dtype=float).ravel()
    e = np.asarray(efficiency, dtype=float).ravel()
    if s.shape != e.shape:
        raise ValueError(f"speed and efficiency differ in length: {s.size} != {e.size}")
    idx = np.flatnonzero(np.isfinite(s) & np.isfinite(e))
    # speed descending, then efficiency descending, then index ascending
    order = idx[np.lexsort((idx, -e[idx], -s[idx]))]
    keep: list[int] = []
    best = -np.inf
    for i in order:
        if e[i] > best:
            keep.append(int(i))
            best = e[i]
    return np.array(keep[::-1], dtype=int)


def _check(front: Front) -> Front:
    s = np.asarray(front[0], dtype=float).ravel()
    e = np.asarray(front[1], dtype=float).ravel()
    if s.shape != e.shape:
        raise ValueError("front speed and efficiency differ in length")
    if s.size and (np.any(s <= 0) or np.any(e <= 0)):
        raise ValueError("fronts are compared on log-log axes: speed and efficiency must be > 0")
    if np.any(np.diff(s) <= 0):
        raise ValueError("front speeds must be strictly ascending")
    return s, e


def _log_eval(front: Front, v: np.ndarray, interp: Interp) -> np.ndarray:
    """log10 efficiency of ``front`` at speeds ``v`` (inside its range), per ``interp``."""
    s, e = front
    if interp == "step":
        k = np.searchsorted(s, v, side="left")
        return np.log10(e[np.clip(k, 0, s.size - 1)])
    if s.size == 1:
        return np.full(np.shape(v), np.log10(e[0]))
    return np.interp(np.log10(v), np.log10(s), np.log10(e))


def _overlap(a: Front, b: Front) -> tuple[float, float] | None:
    if a[0].size == 0 or b[0].size == 0:
        return None
    lo, hi = max(a[0][0], b[0][0]), min(a[0][-1], b[0][-1])
    return (float(lo), float(hi)) if lo <= hi else None


def _breaks(fronts: list[Front], lo: float, hi: float) -> np.ndarray:
    pts = np.concatenate([f[0] for f in fronts] + [np.array([lo, hi])])
    return np.unique(pts[(pts >= lo) & (pts <= hi)])


def _pair_crossings(a: Front, b: Front, lo: float, hi: float, interp: Interp) -> np.ndarray:
    """Speeds in (lo, hi) where sign(log e_a - log e_b) changes."""
    x = _breaks([a, b], lo, hi)
    d = _log_eval(a, x, interp) - _log_eval(b, x, interp)
    d[np.abs(d) <= 1e-12] = 0.0  # rounding noise at a touching point is not a crossing
    if interp == "step":
        # constant on (x[k-1], x[k]]: the value at x[k]; a change between pieces sits at x[k]
        sig = np.sign(d[1:]) if x.size > 1 else np.sign(d)
        at = x[:-1] if x.size > 1 else x
        out, last = [], 0.0
        for k, sg in enumerate(sig):
            if sg != 0 and last != 0 and sg != last:
                out.append(float(at[k]))
            if sg != 0:
                last = sg
        return np.array(out)
    lx = np.log10(x)
    out, last, last_k = [], 0.0, -1
    for k, dk in enumerate(d):
        sg = np.sign(dk)
        if sg == 0:
            continue
        if last != 0 and sg != last:
            if last_k == k - 1:  # straight segment through zero: exact root
                t = d[k - 1] / (d[k - 1] - dk)
                out.append(float(10 ** (lx[k - 1] + t * (lx[k] - lx[k - 1]))))
            else:  # the curves touch on [x[last_k+1], x[k-1]]: take its log-midpoint
                out.append(float(10 ** (0.5 * (lx[last_k + 1] + lx[k - 1]))))
        last, last_k = sg, k
    return np.array(out)


def front_winners(
    fronts: dict[str, Front], interp: Interp = "loglinear", rtol: float = 1e-12
) -> list[Band]:
    """Speed bands ``(lo, hi, winner)`` of the upper envelope of several fronts.

    Each band's winner is the front with the highest efficiency there among the fronts defined
    at that speed ("tie" if two are equal). Speeds where no front is defined are left out.
    """
    fr = {k: _check(f) for k, f in fronts.items() if np.asarray(f[0]).size}
    if not fr:
        return []
    names = list(fr)
    cuts = [f[0] for f in fr.values()]
    for i, p in enumerate(names):
        for q in names[i + 1 :]:
            ov = _overlap(fr[p], fr[q])
            if ov is not None:
                cuts.append(_pair_crossings(fr[p], fr[q], *ov, interp))
    x = np.unique(np.concatenate(cuts))
    lo, hi = (x[:1], x[:1]) if x.size == 1 else (x[:-1], x[1:])
    mid = 10 ** (0.5 * (np.log10(lo) + np.log10(hi)))
    vals = np.full((len(names), mid.size), -np.inf)  # -inf: that front is not defined there
    for j, f in enumerate(fr.values()):
        inside = (f[0][0] <= mid) & (mid <= f[0][-1])
        vals[j, inside] = _log_eval(f, mid[inside], interp)
    defined = np.isfinite(vals).any(axis=0)
    top = vals.max(axis=0)
    best = vals >= top - rtol * np.maximum(1.0, np.abs(top))
    bands: list[Band] = []
    for k in np.flatnonzero(defined):
        who = np.flatnonzero(best[:, k])
        win = names[who[0]] if who.size == 1 else "tie"
        a, b = float(lo[k]), float(hi[k])
        if bands and bands[-1][2] == win and bands[-1][1] == a:
            bands[-1] = (bands[-1][0], b, win)
        else:
            bands.append((a, b, win))
    return bands


def front_crossings(
    front_a: Front,
    front_b: Front,
    names: tuple[str, str] = ("a", "b"),
    interp: Interp = "loglinear",
) -> tuple[np.ndarray, list[Band]]:
    """Speeds where the more efficient of two fronts changes, and the bands between them.

    Only the overlapping speed range is compared (see module docstring for the interpolation).
    Returns ``(crossings, bands)``: crossing speeds ascending, and ``(lo, hi, winner)`` bands
    covering the overlap, winner being ``names[0]``, ``names[1]`` or ``"tie"``. Fronts that do
    not overlap give ``(array([]), [])``.
    """
    a, b = _check(front_a), _check(front_b)
    ov = _overlap(a, b)
    if ov is None:
        return np.array([]), []
    lo, hi = ov
    cross = _pair_crossings(a, b, lo, hi, interp)
    edges = [lo, *cross.tolist(), hi]
    bands: list[Band] = []
    for k in range(len(edges) - 1):
        l, h = edges[k], edges[k + 1]
        x = np.log10(_breaks([a, b], l, h))
        mids = 10 ** (0.5 * (x[:-1] + x[1:])) if x.size > 1 else 10**x
        d = _log_eval(a, mids, interp) - _log_eval(b, mids, interp)
        top = d[np.argmax(np.abs(d))]  # sign is constant between crossings, up to touches
        win = "tie" if abs(top) <= 1e-12 else (names[0] if top > 0 else names[1])
        bands.append((float(l), float(h), win))
    return cross, bands


def efficiency_gain(
    front_lo_cy: Front, front_hi_cy: Front, interp: Interp = "loglinear"
) -> dict[str, float]:
    """Ratio of front efficiencies ``e_hi(v) / e_lo(v)`` at common speeds (e.g. doubled c_yo).

    Both fronts are log-log interpolated at every front point of either inside the overlap;
    returns ``median`` (the headline figure), ``min``, ``max``, ``n`` and the overlap ``lo``,
    ``hi``. Without overlap, the ratios are NaN and ``n`` is 0.
    """
    a, b = _check(front_lo_cy), _check(front_hi_cy)
    ov = _overlap(a, b)
    nan = float("nan")
    if ov is None:
        return {"median": nan, "min": nan, "max": nan, "n": 0, "lo": nan, "hi": nan}
    x = _breaks([a, b], *ov)
    r = 10 ** (_log_eval(b, x, interp) - _log_eval(a, x, interp))
    return {"median": float(np.median(r)), "min": float(r.min()), "max": float(r.max()),
            "n": int(r.size), "lo": ov[0], "hi": ov[1]}
