"""Other readings of the energy model, applied to a finished sweep table without rerunning it.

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

from snake_gait_controller.fronts import Rows, analyse

PAPER_LU_SW = {"a": 6.5e-3, "c": 1.1e-2, "e": 1.5e-2, "g": 5.0e-2}  # sec V.D.1 [m/s]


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
