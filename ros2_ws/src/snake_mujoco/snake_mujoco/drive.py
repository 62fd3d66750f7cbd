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


class _Segments:
    """One quintic smoothstep per end point (m,): from z_from at ``since`` to z_to over dur."""

    def __init__(self, m: int, since: float = 0.0) -> None:
        self.since = np.full(m, since)
        self.dur = np.ones(m)
        self.z_from = np.zeros(m)
        self.z_to = np.zeros(m)

    def at(self, times: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Heights and rates (S, m) at ``times`` (S,)."""
        x, x_dot = _smooth((times[:, None] - self.since) / self.dur)
        dz = self.z_to - self.z_from
        return self.z_from + dz * x, dz * x_dot / self.dur

    def take(self, other: _Segments, sel: np.ndarray) -> None:
        for name in ("since", "dur", "z_from", "z_to"):
            getattr(self, name)[sel] = getattr(other, name)[sel]


class MaskLift:
    """The lift of the graph's simulator. The mask of each control step arrives with it
    (:meth:`switch`), and the masks of the steps ahead may be told (:meth:`anticipate`, read
    off the rule the step's targets carry): then the lift is the offline PitchPlan's, a rise
    starting at the switch that raises an end point and a descent ending at the switch that
    grounds it, each over min(transition, half the raised interval). Where no mask ahead is
    told, or a step's mask is not the one foretold, it is causal: an end point starts moving at
    the step whose mask moves it, from the height it has then, over the transition time."""

    def __init__(self, robot_l: float, lift: Lift, n: int) -> None:
        self.robot_l, self.lift = robot_l, lift
        m = n + 1
        self.cur, self.nxt = _Segments(m), _Segments(m, math.inf)  # nxt: from nxt.since on
        self.raised = np.zeros(m, dtype=bool)  # by the last step's mask
        self.a = np.zeros(m)  # start of each raised interval
        self.b = np.full(m, math.inf)  # its foretold end (inf: not foretold)
        self.tau = np.full(m, lift.transition)  # its transition time

    def _raised(self, grounded: np.ndarray) -> np.ndarray:
        return raised_points(standing(np.asarray(grounded, dtype=bool)[None]))[0]

    def hold(self, grounded: np.ndarray) -> None:
        """Start the run with the end points of ``grounded`` already at their heights."""
        self.raised = self._raised(grounded)
        self.cur = _Segments(self.raised.size)
        self.cur.z_from = self.lift.h * self.raised
        self.cur.z_to = self.cur.z_from.copy()
        self.nxt = _Segments(self.raised.size, math.inf)
        self.a[:], self.b[:], self.tau[:] = 0.0, math.inf, self.lift.transition

    def _move(self, t: float, sel: np.ndarray, z_to: float, dur: float) -> None:
        """End points ``sel`` move from their height at t to z_to over dur (nothing queued)."""
        if sel.any():
            z, _ = self.heights(np.array([t]))
            self.cur.since[sel], self.cur.dur[sel] = t, dur
            self.cur.z_from[sel], self.cur.z_to[sel] = z[0, sel], z_to
            self.nxt.since[sel] = math.inf

    def switch(self, t: float, grounded: np.ndarray, tol: float = 1e-6) -> None:
        """The mask of the step from t on: a foretold switch is already under way; any other
        change starts moving the end point now."""
        due = self.nxt.since <= t + tol
        self.cur.take(self.nxt, due)
        self.nxt.since[due] = math.inf
        now = self._raised(grounded)
        tau = self.lift.transition
        down = self.raised & ~now & (np.abs(self.b - t) > tol)  # grounded, not foretold
        self._move(t, down, 0.0, tau)
        # raised: newly, or still raised past a foretold end (the rule changed)
        up = now & (~self.raised | (self.b <= t + tol))
        self._move(t, up, self.lift.h, tau)
        self.a[up], self.tau[up] = t, tau
        self.b[up | ~now] = math.inf
        self.raised = now

    def anticipate(self, t: float, dt: float, ahead: np.ndarray, tol: float = 1e-6) -> None:
        """The masks (H, n) of the next H steps, step j from t + j dt (j = 1..H): where a
        raised end point will be grounded at b, its raised interval (a, b) gets the offline
        transition min(transition, (b - a) / 2), and its descent is set to end at b."""
        if len(ahead) == 0:
            return
        later = np.array([self._raised(g) for g in ahead])  # (H, m)
        for j in np.flatnonzero(self.raised & np.isinf(self.b)):
            grounded_at = np.flatnonzero(~later[:, j])
            if grounded_at.size == 0:
                continue
            b = t + (grounded_at[0] + 1) * dt
            tau = min(self.lift.transition, 0.5 * (b - self.a[j]))
            self.b[j], self.tau[j] = b, tau
            if abs(self.cur.since[j] - self.a[j]) <= tol and self.cur.z_to[j] > 0.0:
                self.cur.dur[j] = tau  # the rise of this interval: the same transition
        for j in np.flatnonzero(self.raised & np.isfinite(self.b) & np.isinf(self.nxt.since)):
            start = self.b[j] - self.tau[j]
            if start < t + dt - tol and self.cur.z_to[j] > 0.0:  # the descent starts now
                s0 = max(start, t)
                z0 = float(self.cur.at(np.array([s0]))[0][0, j])
                self.nxt.since[j], self.nxt.dur[j] = s0, self.b[j] - s0
                self.nxt.z_from[j], self.nxt.z_to[j] = z0, 0.0

    def heights(self, times: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """End-point heights z and rates (S, n+1) at ``times`` (the smoothstep of drive.py)."""
        z, z_dot = self.cur.at(times)
        zn, zn_dot = self.nxt.at(times)
        later = times[:, None] >= self.nxt.since
        return np.where(later, zn, z), np.where(later, zn_dot, z_dot)

    def references(self, times: np.ndarray, phi: np.ndarray, phi_dot: np.ndarray
                   ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Pitch references (S, n-1), rates and elevations (S, n), as PitchPlan.references."""
        return PitchPlan.references(self, times, phi, phi_dot)
