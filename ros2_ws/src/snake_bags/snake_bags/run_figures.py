"""The figures of a recorded run (bag_analysis.Run): distance, speed and efficiency (eq 56) from
the recorded CM, the energies from the last /energy/state, and eq 41 re-integrated from the
joint states with the energy ledger, so the monitor can be cross-checked. A run counts as
clean only when the recorder said it is complete and the simulator reported no error."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from snake_gait_controller.run_monitor import GaitSegment
from snake_model.energy import DEFAULT_READING, EnergyAccumulator, energy_efficiency

from snake_bags.bag_analysis import Run


def joint_state_energy(run: Run) -> tuple[np.ndarray, np.ndarray]:
    """Cumulative (E_yaw, E_pitch) [J] on ``run.t`` re-integrated from the joint states with
    the monitor's ledger (energy.EnergyAccumulator), under the run's energy reading."""
    reading = str(run.settings.get("energy_reading", DEFAULT_READING))
    acc = EnergyAccumulator(run.tau.shape[1] if run.tau.ndim == 2 else 0)
    e_yaw, e_pitch = np.zeros(run.t.size), np.zeros(run.t.size)
    for k, t in enumerate(run.t):
        if acc.t is not None and not t > acc.t:  # a repeated stamp adds nothing
            e_yaw[k], e_pitch[k] = e_yaw[k - 1], e_pitch[k - 1]
            continue
        acc.add(float(t), np.nan_to_num(run.tau[k]), np.nan_to_num(run.phi_dot[k]),
                np.nan_to_num(run.tau_hat[k]))
        ledger = acc.ledger().per_joint(reading)
        e_yaw[k], e_pitch[k] = float(ledger[0].sum()), float(ledger[1].sum())
    return e_yaw, e_pitch


def _pattern(run: Run) -> dict[str, Any]:
    """The grounding rule the run started with (lift_phase, lift_windows, and 'paper' or
    'family' as run_monitor.GaitSegment labels it); None where the bag has no YawTargets."""
    p = run.params
    if run.lift_phase is None or run.lift_windows is None or "k_phi" not in p:
        return {"lift_phase": None, "lift_windows": None, "pattern": None}
    seg = GaitSegment(0, run.gait, p["alpha"], p["omega"], p["t_shape"], p["k_phi"],
                      run.lift_phase, run.lift_windows)
    return {"lift_phase": seg.lift_phase, "lift_windows": seg.lift_windows,
            "pattern": seg.pattern}


def run_figures(run: Run) -> dict[str, Any]:
    """The locomotion figures of a run (eq 56) and the joint-state cross-check of eqs 41-42."""
    nan = float("nan")
    if run.cm_t.size >= 1:
        disp = run.cm_xy[-1] - run.cm_xy[0]
        distance = float(np.hypot(*disp))
        duration = float(run.cm_t[-1] - run.cm_t[0])
        t_end = float(run.cm_t[-1])
    else:
        distance, duration = nan, float(run.t[-1] - run.t[0]) if run.t.size else nan
        t_end = float(run.t[-1]) if run.t.size else nan
    es = run.energy
    if es.t.size:
        e_yaw, e_pitch = float(es.e_yaw_total[-1]), float(es.e_pitch_total[-1])
        e_total = float(es.e_total[-1])
    else:
        e_yaw = e_pitch = e_total = nan
    jy, jp = joint_state_energy(run)
    ey_js = float(jy[-1]) if jy.size else nan
    ep_js = float(jp[-1]) if jp.size else nan
    return {
        "bag": run.path, "gait": run.gait,
        "alpha": run.params.get("alpha", nan), "omega": run.params.get("omega", nan),
        "T": run.params.get("t_shape", nan), "k_phi": run.params.get("k_phi", nan),
        **_pattern(run),
        "links": run.n, "c_xo": run.c_xo, "c_yo": run.c_yo, "friction": run.friction,
        "t_end": t_end, "duration": duration, "distance": distance,
        "speed": distance / duration if duration > 0 else nan,
        "efficiency": energy_efficiency(distance, e_total) if math.isfinite(e_total) else nan,
        "E_yaw": e_yaw, "E_pitch": e_pitch, "E_total": e_total,
        "E_pitch_ratio": e_pitch / e_total if e_total > 0 else nan,
        "energy_reading": run.settings.get("energy_reading", DEFAULT_READING),
        "complete": run.complete, "clean": not run.faults,
        "faults": list(run.faults),
        "status": run.settings.get("status", "unknown"),
        "infeasible_steps": run.settings.get("infeasible_steps"),
        "changes": list(run.settings.get("changes") or []),  # run-time changes, by step
        "E_yaw_joint_states": ey_js, "E_pitch_joint_states": ep_js,
        "distance_monitor": float(es.distance[-1]) if es.t.size else nan,
        "speed_monitor": float(es.speed[-1]) if es.t.size else nan,
        "counts": dict(run.counts),
    }
