"""The figures of one finished simulation (speed, efficiency, energies) and its time series."""

from dataclasses import asdict, dataclass, field

import numpy as np

from snake_model.energy import JointEnergies, RunFigures
from snake_model.engine.case import Case
from snake_model.physics.kinematics import center_of_mass, link_angles
from snake_model.physics.robot import Robot


@dataclass(frozen=True)
class Result:
    """Figures of one simulation, and its time series when recorded."""

    case: Case
    figures: RunFigures  # under case.energy_reading
    joints: JointEnergies  # the per-joint ledger (``joint`` reading)
    cm_start: np.ndarray
    cm_end: np.ndarray
    steps: int
    infeasible_steps: int
    series: dict[str, np.ndarray] = field(default_factory=dict)

    @property
    def speed(self) -> float:
        return self.figures.speed

    @property
    def efficiency(self) -> float:
        return self.figures.efficiency

    @property
    def E_total(self) -> float:
        return self.figures.energy.E_total

    @property
    def E_yaw(self) -> float:
        return self.figures.energy.E_yaw

    @property
    def E_pitch(self) -> float:
        return self.figures.energy.E_pitch

    @property
    def e_yaw(self) -> np.ndarray:
        """Yaw energy per joint [J] under the case's reading."""
        return self.joints.per_joint(self.case.energy_reading)[0]

    @property
    def e_pitch(self) -> np.ndarray:
        return self.joints.per_joint(self.case.energy_reading)[1]

    @property
    def status(self) -> str:
        """ok, infeasible (some steps fell back to all links grounded) or non-finite."""
        values = (self.speed, self.E_total, *self.cm_end)
        if not all(np.isfinite(v) for v in values):
            return "non-finite"
        return "ok" if self.infeasible_steps == 0 else "infeasible"

    def summary(self) -> dict:
        """JSON-ready figures (the `simulate --json` object)."""
        return {
            **asdict(self.case),
            "k_phi": self.case.k,
            "status": self.status,
            **self.figures.columns(),
            "cm_start": self.cm_start.tolist(),
            "cm_end": self.cm_end.tolist(),
            "t_end": self.case.t_end,
            "steps": self.steps,
            "infeasible_steps": self.infeasible_steps,
        }


def center_of_mass_of_state(y: np.ndarray, robot: Robot) -> np.ndarray:
    """CM of the robot in the state y = [q, ...]."""
    return center_of_mass(y[0], y[1], link_angles(y[2], y[3:robot.n + 2]), robot.l)


def make_result(case: Case, y: np.ndarray, cm_start: np.ndarray, steps: int, infeasible: int,
                series: dict[str, np.ndarray]) -> Result:
    """The figures of a finished state y = [q, q_dot, yaw work, yaw heat, pitch heat]."""
    n1 = case.links - 1
    joints = JointEnergies(y[-3 * n1:-2 * n1].copy(), y[-2 * n1:-n1].copy(), y[-n1:].copy())
    cm_end = center_of_mass_of_state(y, case.robot)
    distance = float(np.linalg.norm(cm_end - cm_start))
    figures = RunFigures(distance, case.t_end, joints.figures(case.energy_reading))
    return Result(case=case, figures=figures, joints=joints, cm_start=cm_start, cm_end=cm_end,
                  steps=steps, infeasible_steps=infeasible, series=series)
