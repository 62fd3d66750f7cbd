"""The figures of one finished simulation (speed, efficiency, energies) and its time series."""

from dataclasses import asdict, dataclass, field

import numpy as np
from snake_sim.kinematics import center_of_mass, link_angles
from snake_sim.robot import Robot

from snake_gait_controller.case import Case
from snake_gait_controller.energy import energy_efficiency


@dataclass
class Result:
    """Figures of one simulation, and its time series when recorded."""

    case: Case
    speed: float
    efficiency: float
    E_total: float
    E_yaw: float
    E_pitch: float
    cm_start: np.ndarray
    cm_end: np.ndarray
    steps: int
    infeasible_steps: int
    e_yaw: np.ndarray  # per joint [J]
    e_pitch: np.ndarray  # per joint [J]
    series: dict[str, np.ndarray] = field(default_factory=dict)

    @property
    def status(self) -> str:
        return "ok" if self.infeasible_steps == 0 else "infeasible"

    def summary(self) -> dict:
        """JSON-ready figures (the `simulate --json` object)."""
        return {
            **asdict(self.case),
            "k_phi": self.case.k,
            "status": self.status,
            "speed": self.speed,
            "efficiency": self.efficiency,
            "E_total": self.E_total,
            "E_yaw": self.E_yaw,
            "E_pitch": self.E_pitch,
            "E_pitch_ratio": self.E_pitch / self.E_total if self.E_total > 0 else float("nan"),
            "distance": float(np.linalg.norm(self.cm_end - self.cm_start)),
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
    robot = case.robot
    n1 = robot.n - 1
    e_yaw, e_pitch = y[-2 * n1:-n1], y[-n1:]
    cm_end = center_of_mass_of_state(y, robot)
    distance = float(np.linalg.norm(cm_end - cm_start))
    E_yaw, E_pitch = float(e_yaw.sum()), float(e_pitch.sum())
    E_total = E_yaw + E_pitch  # eq 42
    return Result(
        case=case,
        speed=distance / case.t_end,
        efficiency=energy_efficiency(distance, E_total),
        E_total=E_total,
        E_yaw=E_yaw,
        E_pitch=E_pitch,
        cm_start=cm_start,
        cm_end=cm_end,
        steps=steps,
        infeasible_steps=infeasible,
        e_yaw=e_yaw,
        e_pitch=e_pitch,
        series=series,
    )
