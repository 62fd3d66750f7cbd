"""Readings of the energy model applied to a finished sweep table, without rerunning it.

``under_reading`` gives a table's rows under the ``joint`` or ``motor`` reading of eq 41
(snake_model.energy), from the separate columns every row carries: the yaw work, the
yaw heat and the pitch heat. ``scale_pitch_energy`` and ``pitch_scale_scan`` scale the pitch
heat alone by one factor s.

A run's pitch energy enters its efficiency only through E_total = E_yaw + E_pitch (eq 42), and
E_pitch is the Joule heat gamma_pitch / r_pitch^2 tau_hat^2 (eq 41 with omega = 0). Any reading
that changes the pitch motors' heat coefficient (gamma_pitch, r_pitch), or drops the pitch heat,
scales E_pitch by one factor s: efficiency(s) = distance / (E_yaw + s E_pitch). Scanning s shows
which reading, if any, moves our fronts onto the paper's critical speeds. The model itself is
never changed.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from typing import Any

from snake_model.energy import EnergyFigures, RunFigures, check_reading
from snake_model.spec import PAPER_LU_SW_CRITICAL as PAPER_LU_SW

from snake_study.fronts import Rows, analyse


def under_reading(rows: Rows, reading: str) -> Rows:
    """The rows with their energies and efficiency under ``reading``: the same ledger
    (energy.EnergyFigures) a run with ``--energy-reading reading`` uses. Rows without the
    energy terms (error rows) are returned as they are."""
    check_reading(reading)
    out = []
    for r in rows:
        try:
            energy = EnergyFigures.from_columns(r).under(reading)
            figures = RunFigures(float(r["distance"]), float(r["t_end"]), energy)
        except (KeyError, TypeError, ValueError):
            out.append(r)
            continue
        cols = figures.columns()
        out.append({**r, **{k: v for k, v in cols.items() if k not in ("speed", "distance")}})
    return out


def scale_pitch_energy(rows: Rows, s: float) -> Rows:
    """Rows as if the pitch heat were s times eq 41's (s = 0: pitch joints cost nothing)."""
    out = []
    for r in rows:
        try:
            distance = float(r["speed"]) * float(r["t_end"])
            e_total = float(r["E_yaw"]) + s * float(r["E_pitch"])
        except (KeyError, TypeError, ValueError):
            out.append(r)
            continue
        eff = distance / e_total if e_total > 0 else math.nan
        out.append({**r, "E_pitch": s * float(r["E_pitch"]), "E_total": e_total,
                    "efficiency": eff})
    return out


def lu_sw_crossings(analysis: Mapping[str, Any], envs: Iterable[str]) -> dict[str, list[float]]:
    """Speeds where the better of LU and SW changes along their joint envelope, per env."""
    out = {}
    for env in envs:
        c = analysis["envs"].get(env, {}).get("crossings", {}).get("LU-SW")
        out[env] = list(c["switches"]) if c else []
    return out


def pitch_scale_scan(rows: Rows, scales: Sequence[float],
                     envs: Iterable[str] = tuple(PAPER_LU_SW)) -> list[dict[str, Any]]:
    """For each scale s: the LU/SW switch speeds per environment and the factor by which the
    lowest one misses the paper's critical speed (NaN where the winner never changes)."""
    envs = list(envs)
    table = []
    for s in scales:
        cross = lu_sw_crossings(analyse(scale_pitch_energy(rows, s)), envs)
        miss = {e: (min(v) / PAPER_LU_SW[e] if v else math.nan) for e, v in cross.items()}
        table.append({"scale": s, "crossings": cross, "miss_factor": miss})
    return table
