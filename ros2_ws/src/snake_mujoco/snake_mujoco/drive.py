"""The gait drive of the 3D model: yaw servo references from the serpenoid (eqs 53-55) through
the graph's reference interpolation (quintic Hermite between control targets), and pitch
references that realise the grounding mask of the planar engine (`Case.mask`, switch instants
`Case.breakpoints`): a lifted link rises off the floor by the lift height h.

Heights are set at the n + 1 link end points (head, joints, tail): an end point is raised to h
when every link that meets there is lifted, and stays on the floor otherwise, so a grounded
link lies flat and a lifted link next to a grounded one slopes up from their common joint
(its low end then clears the floor by r sin(slope), as the capsule spans the link exactly). A
lone lifted link between two grounded ones cannot leave the floor this way; `lone_lifted`
counts such instants. The rise starts at the switch that lifts the end point and the descent
ends at the switch that grounds it, each over the transition time (halved where the lifted
interval is shorter than two transitions), on the quintic smoothstep 10 x^3 - 15 x^4 + 6 x^5
(zero velocity and acceleration at both ends).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from snake_model.engine.case import Case
from snake_model.engine.simulation import INTERIOR
from snake_model.gait.serpenoid import serpenoid
from snake_model.physics.reference import hermite5_stages

LIFT_HEIGHT = 0.005  # [m] h: clears the floor by 25x the rest penetration and keeps each
#                      lifted link's horizontal projection within 0.4 % of 2 l (cos of the slope)
TRANSITION = 0.1  # [s] rise and descent time of a lifted end point (a hobby servo's 5 mm)
CONTROL_DT = 0.01  # [s] the interval of the yaw targets (the ROS graph's control step)


@dataclass(frozen=True)
class Lift:
    """The lift of the 3D model: height h [m] and transition time [s]."""

    h: float = LIFT_HEIGHT
    transition: float = TRANSITION

    def __post_init__(self) -> None:
        if not (isinstance(self.h, int | float) and math.isfinite(self.h) and 0 < self.h <= 0.1):
            raise ValueError(f"lift_height must be in (0, 0.1] m; got {self.h!r}")
        if not (isinstance(self.transition, int | float) and math.isfinite(self.transition)
                and 0 < self.transition <= 10.0):
            raise ValueError(f"transition must be in (0, 10] s; got {self.transition!r}")


def yaw_references(case: Case, times: np.ndarray, control_dt: float = CONTROL_DT
                   ) -> np.ndarray:
    """(phi, phi_dot, phi_ddot) (S, 3, n-1) at increasing ``times``: the serpenoid (eq 54-55)
    at the control instants k control_dt, and the quintic Hermite curve between them."""
    out = np.empty((times.size, 3, case.links - 1))
    k = np.floor(times / control_dt + 1e-9).astype(np.int64)
    for kk in np.unique(k):
        sel = k == kk
        t0 = kk * control_dt
        start = serpenoid(case.omega * t0, case.omega, case.alpha, case.T, case.links)
        end = serpenoid(case.omega * (t0 + control_dt), case.omega, case.alpha, case.T,
                        case.links)
        out[sel] = hermite5_stages(start, end, control_dt, times[sel] - t0)
    return out


def mask_pieces(case: Case) -> tuple[np.ndarray, np.ndarray]:
    """The breakpoints (P+1,) of the planar engine and the mask (P, n) of each piece, read as
    the engine reads it (at INTERIOR of the piece). A mask with fewer than 3 grounded links
    cannot stand: as in the planar engine, its lifted links drop (every link grounded)."""
    bp = case.breakpoints()
    masks = np.array([case.mask(a + INTERIOR * (b - a)) for a, b in zip(bp[:-1], bp[1:],
                                                                          strict=True)])
    return bp, standing(masks)


def standing(masks: np.ndarray) -> np.ndarray:
    """The masks (P, n) as the planar engine applies them: fewer than 3 grounded links
    cannot stand, so their lifted links drop (every link grounded)."""
    masks = np.array(masks, dtype=bool)
    masks[masks.sum(axis=1) < 3] = True
    return masks


def raised_points(masks: np.ndarray) -> np.ndarray:
    """(P, n+1): end point j is raised when every link meeting there (j and j+1) is lifted."""
    lifted = ~masks
    front = np.concatenate((lifted[:, :1], lifted), axis=1)  # link j (j = 0: link 1 itself)
    rear = np.concatenate((lifted, lifted[:, -1:]), axis=1)  # link j+1 (j = n: link n)
    return front & rear


def _smooth(x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Quintic smoothstep and its derivative on x in [0, 1]."""
    x = np.clip(x, 0.0, 1.0)
    return x**3 * (10.0 + x * (-15.0 + 6.0 * x)), 30.0 * x**2 * (1.0 - x) ** 2


@dataclass(frozen=True)
class PitchPlan:
    """The lifted intervals of every end point over a run, and the pitch references."""

    robot_l: float
    lift: Lift
    intervals: tuple[tuple[tuple[float, float], ...], ...]  # per end point: (a, b) lifted
    lone_lifted: float  # time [s] during which some lifted link cannot leave the floor
    t_end: float

    @classmethod
    def of(cls, case: Case, lift: Lift) -> PitchPlan:
        bp, masks = mask_pieces(case)
        raised = raised_points(masks)
        intervals = []
        for j in range(case.links + 1):
            runs, start = [], None
            for p, up in enumerate(raised[:, j]):
                if up and start is None:
                    start = bp[p]
                if not up and start is not None:
                    runs.append((float(start), float(bp[p])))
                    start = None
            if start is not None:
                runs.append((float(start), float(bp[-1])))
            intervals.append(tuple(runs))
        lifted = ~masks
        lone = lifted & ~raised[:, :-1] & ~raised[:, 1:]  # lifted, neither end point raised
        lone_time = float(np.sum(np.diff(bp)[lone.any(axis=1)]))
        return cls(case.robot.l, lift, tuple(intervals), lone_time, float(bp[-1]))

    def heights(self, times: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """End-point heights z and their rates (S, n+1) at ``times``: h on a lifted interval,
        the smoothstep up from its start and down to its end (none at t = 0 or the run's end)."""
        z = np.zeros((times.size, len(self.intervals)))
        z_dot = np.zeros_like(z)
        h, t_end = self.lift.h, self.t_end
        for j, runs in enumerate(self.intervals):
            for a, b in runs:
                tau = min(self.lift.transition, 0.5 * (b - a))
                first, last = a <= 0.0, b >= t_end  # lifted from the start, to the end
                inside = (first | (times >= a)) & (last | (times <= b))
                if not inside.any():
                    continue
                t = times[inside]
                up, up_dot = (np.ones_like(t), 0 * t) if first else _smooth((t - a) / tau)
                down, down_dot = (np.ones_like(t), 0 * t) if last else _smooth((b - t) / tau)
                z[inside, j] = h * up * down
                z_dot[inside, j] = h * (up_dot / tau * down - up * down_dot / tau)
        return z, z_dot

    def peak_acceleration(self) -> float:
        """The largest vertical acceleration of a lifted end point's reference [m/s^2]: the
        smoothstep's peak second derivative, (10 / sqrt 3) h / tau^2, at the shortest
        transition tau of the run (0 without a transition)."""
        taus = [min(self.lift.transition, 0.5 * (b - a)) for runs in self.intervals
                for a, b in runs if a > 0.0 or b < self.t_end]
        return 10.0 / math.sqrt(3.0) * self.lift.h / min(taus) ** 2 if taus else 0.0

    def settled(self, times: np.ndarray) -> np.ndarray:
        """(S,) True where no end point is rising or descending."""
        z, _ = self.heights(times)
        return np.all((z == 0.0) | (z == self.lift.h), axis=1)

    def references(self, times: np.ndarray, phi: np.ndarray, phi_dot: np.ndarray
                   ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Pitch references (S, n-1), their rates, and each link's elevation beta (S, n) at
        ``times``, for the yaw angles phi (S, n-1) and rates: sin beta_i = (z_i - z_{i-1}) / (2 l)
        (rear end above the front), solved joint by joint from the head (`pitch_angles`).
        The rates are the central difference over DIFF_STEP."""
        z, _ = self.heights(times)
        beta = elevations(z, self.robot_l)
        pitch = pitch_angles(phi, beta)
        zp, _ = self.heights(times + DIFF_STEP)
        zm, _ = self.heights(times - DIFF_STEP)
        ahead = pitch_angles(phi + DIFF_STEP * phi_dot, elevations(zp, self.robot_l))
        behind = pitch_angles(phi - DIFF_STEP * phi_dot, elevations(zm, self.robot_l))
        return pitch, (ahead - behind) / (2.0 * DIFF_STEP), beta


DIFF_STEP = 1e-6  # [s] of the central difference of the pitch references


def elevations(z: np.ndarray, l: float) -> np.ndarray:
    """Link elevations beta (S, n) from the end-point heights z (S, n+1)."""
    return np.arcsin(np.clip(np.diff(z, axis=1) / (2.0 * l), -1.0, 1.0))


def _rot(axis: int, angle: np.ndarray) -> np.ndarray:
    """Rotations (S, 3, 3) about z (axis 2) or y (axis 1) by ``angle`` (S,)."""
    c, s = np.cos(angle), np.sin(angle)
    out = np.zeros(angle.shape + (3, 3))
    if axis == 2:
        out[:, 0, 0], out[:, 0, 1], out[:, 1, 0], out[:, 1, 1], out[:, 2, 2] = c, -s, s, c, 1.0
    else:
        out[:, 0, 0], out[:, 0, 2], out[:, 2, 0], out[:, 2, 2], out[:, 1, 1] = c, s, -s, c, 1.0
    return out


def pitch_angles(phi: np.ndarray, beta: np.ndarray) -> np.ndarray:
    """The pitch joint angles (S, n-1) that give link i+1 the elevation beta_{i+1} after the yaw
    phi_i, the chain walked from the head (frame R_z(theta_1) R_y(-beta_1), no roll; theta_1
    does not change an elevation). Link i+1's frame is F_i R_z(phi_i) R_y(p_i), so its axis'
    vertical part is A cos p - B sin p with A, B the vertical parts of the x and z columns of
    F_i R_z(phi_i): p = acos(sin beta / hypot(A, B)) - atan2(B, A), the root near zero."""
    S, n = beta.shape
    frame = _rot(1, -beta[:, 0])
    out = np.empty((S, n - 1))
    for i in range(n - 1):
        w = frame @ _rot(2, phi[:, i])
        a, b = w[:, 2, 0], w[:, 2, 2]
        r = np.hypot(a, b)
        p = np.arccos(np.clip(np.sin(beta[:, i + 1]) / r, -1.0, 1.0)) - np.arctan2(b, a)
        p = np.where(p > np.pi, p - 2 * np.pi, p)
        alt = -np.arccos(np.clip(np.sin(beta[:, i + 1]) / r, -1.0, 1.0)) - np.arctan2(b, a)
        p = np.where(np.abs(alt) < np.abs(p), alt, p)
        out[:, i] = p
        frame = w @ _rot(1, p)
    return out


class MaskLift:
    """The lift of the graph's simulator, causal: the mask of each control step arrives with
    it, so an end point starts rising (or descending) at the step whose mask raises (grounds)
    it, over the transition time, from the height it has then (the offline PitchPlan knows
    the switches ahead and ends each descent at its switch; this one starts it there)."""

    def __init__(self, robot_l: float, lift: Lift, n: int) -> None:
        self.robot_l, self.lift = robot_l, lift
        self.z_from = np.zeros(n + 1)
        self.z_to = np.zeros(n + 1)
        self.since = np.zeros(n + 1)

    def hold(self, grounded: np.ndarray) -> None:
        """Start the run with the end points of ``grounded`` already at their heights."""
        self.z_from = self.z_to = self.lift.h * raised_points(standing(grounded[None]))[0]

    def switch(self, t: float, grounded: np.ndarray) -> None:
        """The mask of the step from t on: end points whose target changes start moving."""
        target = self.lift.h * raised_points(standing(grounded[None]))[0]
        moved = target != self.z_to
        if moved.any():
            z, _ = self.heights(np.array([t]))
            self.z_from = np.where(moved, z[0], self.z_from)
            self.since = np.where(moved, t, self.since)
            self.z_to = target

    def heights(self, times: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """End-point heights z and rates (S, n+1) at ``times`` (the smoothstep of drive.py)."""
        tau = self.lift.transition
        x, x_dot = _smooth((times[:, None] - self.since) / tau)
        dz = self.z_to - self.z_from
        return self.z_from + dz * x, dz * x_dot / tau

    def references(self, times: np.ndarray, phi: np.ndarray, phi_dot: np.ndarray
                   ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Pitch references (S, n-1), rates and elevations (S, n), as PitchPlan.references."""
        return PitchPlan.references(self, times, phi, phi_dot)
