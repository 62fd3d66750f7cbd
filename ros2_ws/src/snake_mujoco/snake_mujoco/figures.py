"""The figures of a 3D run: speed and efficiency (eq 56), the energies of eqs 41-42 applied to
the servos' torques and joint rates (yaw and pitch, both readings, through snake_model.energy),
and what only the 3D model gives: the normal forces against the planar equilibrium
(EquilibriumSolver, eqs 33-40), the clearance of the lifted links and the slip of the grounded
ones.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field
from typing import Any

import mujoco
import numpy as np
from snake_model.energy import (
    GAMMA_PITCH,
    R_PITCH,
    EnergyFigures,
    PitchWorkEnergy,
    energy_efficiency,
    heat_power,
    mechanical_power,
    yaw_heat_power,
)
from snake_model.engine.case import Case
from snake_model.physics.statics import EquilibriumSolver

from snake_mujoco.drive import PitchPlan, mask_pieces
from snake_mujoco.engine import Options3D, Run, resolved

STATICS_SAMPLES = 400  # at most this many instants of a run are compared with the statics


Energy3D = PitchWorkEnergy  # the 3D run's energies (snake_model.energy)


def energies(run: Run, reading: str) -> Energy3D:
    """Eq 41 per joint and term, integrated over the step samples by the trapezoid rule."""
    def integral(power: np.ndarray) -> float:
        return float(np.trapezoid(power, run.t, axis=0).sum())

    planar = EnergyFigures(integral(mechanical_power(run.tau_yaw, run.rate_yaw)),  # eq 41
                           integral(yaw_heat_power(run.tau_yaw)),
                           integral(heat_power(run.tau_pitch, GAMMA_PITCH, R_PITCH)), reading)
    return Energy3D(planar, integral(mechanical_power(run.tau_pitch, run.rate_pitch)))


@dataclass(frozen=True)
class Contact3D:
    """Normal forces against the statics, clearance and slip over the sampled instants."""

    t: np.ndarray  # (K,) sampled instants
    p: np.ndarray  # (K, n) MuJoCo's normal forces
    p_statics: np.ndarray  # (K, n) the planar equilibrium of the reference shape and mask
    mask: np.ndarray  # (K, n) the planar mask
    statics_infeasible: int
    p_rms: float  # RMS of p - p_statics over links and instants, / (m g)
    p_rms_settled: float  # the same away from the lift transitions
    sum_error: float  # max |sum p / (n m g) - 1|
    clearance_min: float  # lowest lifted link above the floor [m] (NaN: none lifted)
    clearance_mean: float
    slip_rms: float  # RMS horizontal speed of the grounded links' centres [m/s]
    lifted_touching: float  # share of lifted-link instants with a contact force


def contact_figures(case: Case, run: Run, opts: Options3D) -> Contact3D:
    """Compare the run's normal forces with the planar equilibrium at up to STATICS_SAMPLES
    instants; the clearance and slip are read at every step."""
    robot = case.robot
    mg = robot.m * robot.g
    bp, masks = mask_pieces(case)
    piece = np.clip(np.searchsorted(bp, run.t, side="right") - 1, 0, len(masks) - 1)
    mask_all = masks[piece]
    stride = max(1, math.ceil(run.t.size / STATICS_SAMPLES))
    k = np.arange(0, run.t.size, stride)
    solver = EquilibriumSolver(robot.n, robot.m, robot.l, robot.g)
    p_eq = np.empty((k.size, robot.n))
    infeasible = 0
    for pc in np.unique(piece[k]):
        sel = piece[k] == pc
        rows = k[sel]
        phi = run.phi_ref[rows]
        p, _, solved = solver.solve_path(phi, masks[pc], np.zeros_like(phi))
        for i in np.flatnonzero(~solved):  # as the planar engine: the lifted links drop
            infeasible += 1
            p[i] = solver.solve(phi[i], np.ones(robot.n, dtype=bool)).p
        p_eq[sel] = p
    err = (run.p[k] - p_eq) / mg
    settled = PitchPlan.of(case, opts.lift).settled(run.t[k])  # no end point moving
    lifted = ~mask_all
    clear = run.clearance[lifted]
    grounded_speed = run.speed_xy[mask_all]
    return Contact3D(
        t=run.t[k], p=run.p[k], p_statics=p_eq, mask=mask_all[k], statics_infeasible=infeasible,
        p_rms=float(np.sqrt(np.mean(err**2))),
        p_rms_settled=float(np.sqrt(np.mean(err[settled] ** 2))) if settled.any() else math.nan,
        sum_error=float(np.max(np.abs(run.p.sum(axis=1) / robot.weight - 1.0))),
        clearance_min=float(clear.min()) if clear.size else math.nan,
        clearance_mean=float(clear.mean()) if clear.size else math.nan,
        slip_rms=float(np.sqrt(np.mean(grounded_speed**2))) if grounded_speed.size else math.nan,
        lifted_touching=float(np.mean(run.p[lifted] > 1e-9 * mg)) if lifted.any() else 0.0)


@dataclass(frozen=True)
class Result3D:
    """The figures of one 3D run, with the planar engine's summary fields first."""

    case: Case
    opts: Options3D
    energy: Energy3D
    contact: Contact3D
    cm_start: np.ndarray
    cm_end: np.ndarray
    steps: int
    yaw_rms: float  # RMS yaw tracking error [rad]
    run: Run | None = field(default=None, repr=False)

    @property
    def series(self) -> dict[str, np.ndarray]:
        """The recorded time series (empty unless simulate(record=True))."""
        if self.run is None:
            return {}
        return {key: np.asarray(value) for key, value in vars(self.run).items()
                if isinstance(value, np.ndarray)}

    @property
    def distance(self) -> float:
        return float(np.linalg.norm(self.cm_end - self.cm_start))

    @property
    def speed(self) -> float:
        return self.distance / self.case.t_end

    @property
    def efficiency(self) -> float:
        return energy_efficiency(self.distance, self.energy.E_total)  # eq 56

    @property
    def status(self) -> str:
        values = (self.speed, self.energy.E_total, *self.cm_end)
        return "ok" if all(np.isfinite(v) for v in values) else "non-finite"

    def summary(self) -> dict[str, Any]:
        """The `simulate --json` object: the planar engine's fields, then the 3D ones."""
        c, m, ct = self.case, resolved(self.opts.model, self.case), self.contact
        return {
            **asdict(c), "k_phi": c.k, "status": self.status,
            "speed": self.speed, "efficiency": self.efficiency, **self.energy.columns(),
            "distance": self.distance, "cm_start": self.cm_start.tolist(),
            "cm_end": self.cm_end.tolist(), "t_end": c.t_end, "steps": self.steps,
            "infeasible_steps": ct.statics_infeasible,
            "engine": "mujoco", "mujoco_version": mujoco.__version__, "friction": m.law,
            "E_pitch_work": self.energy.pitch_work,
            "dt": c.t_end / self.steps, "timeconst": m.timeconst, "servo_hz": m.servo_hz,
            "mu_x": m.mu[0] if m.mu else 0.0, "mu_y": m.mu[1] if m.mu else 0.0,
            "radius": m.radius,
            "lift_height": self.opts.lift.h, "transition": self.opts.lift.transition,
            "p_source": self.opts.p_source, "yaw_tracking_rms": self.yaw_rms,
            "p_rms_error": ct.p_rms, "p_rms_error_settled": ct.p_rms_settled,
            "p_sum_error": ct.sum_error, "clearance_min": ct.clearance_min,
            "clearance_mean": ct.clearance_mean, "slip_rms": ct.slip_rms,
            "lifted_touching": ct.lifted_touching,
        }
