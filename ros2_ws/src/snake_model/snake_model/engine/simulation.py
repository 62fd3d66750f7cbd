"""Offline simulation of one gait: the serpenoid driven through the computed-torque law, with
normal forces from the vertical equilibrium and the DC-motor energy model.

The yaw joints follow eq 54 exactly (phi_ddot = u, eq 52, from a state on the reference). The
grounding mask switches at closed-form phases; the integration is split there and each piece is
integrated on equal sub-steps with classical RK4 or, for Coulomb friction with
``Case.integrator == "implicit"``, the extrapolated backward-Euler step of physics.implicit
(``"set-valued"``: the same step on the unregularised law, epsilon = 0).
"""

from collections.abc import Sequence
from dataclasses import fields

import numpy as np

from snake_model.energy import mechanical_power, pitch_power, yaw_heat_power
from snake_model.engine.case import STEPS_PER_PERIOD, Case
from snake_model.engine.result import Result, center_of_mass_of_state, make_result
from snake_model.gait.serpenoid import serpenoid
from snake_model.physics.dynamics import base_velocity_at_rest, dynamics_of
from snake_model.physics.friction import DEFAULT_LAW, SLIP_SPEED, coefficients
from snake_model.physics.implicit import ImplicitCoulomb, SetValuedCoulomb, extrapolated_integral
from snake_model.physics.integrator import rk4_steps, rk4_weights
from snake_model.physics.statics import EquilibriumSolver
from snake_model.physics.tracking import Contact, closed_loop, max_stable_step

__all__ = ["STEPS_PER_PERIOD", "Case", "Result", "initial_state", "simulate", "simulate_batch",
           "simulate_summary", "simulate_summaries"]

INTERIOR = np.sqrt(2.0) - 1.0  # where a piece's mask is read: off the symmetric touch points


BLOCK = 256  # RK4 steps whose stage data are worked out together


class _Stages:
    """What each RK4 stage time of a piece needs and that does not depend on the state: the
    serpenoid reference (eqs 54-55), the equilibrium of its shape (eqs 33-40) and the friction of
    every environment of the batch (sec V). One solve per distinct stage time serves the batch."""

    def __init__(self, cases: Sequence[Case], solver: EquilibriumSolver) -> None:
        self.case, self.solver, self.robot = cases[0], solver, cases[0].robot
        self.c_xo = np.array([[c.c_xo] for c in cases])  # (B, 1)
        self.c_yo = np.array([[c.c_yo] for c in cases])
        self.infeasible = 0

    def at(self, times: np.ndarray, mask: np.ndarray,
           window: tuple[float, float]) -> dict[str, np.ndarray]:
        """Stage data at the times (S,): refs (S, 3, n-1), p, tau_hat, c_x, c_y, c_theta. The
        equilibrium is solved for the shape at the time clipped into ``window``, the piece's
        Case.equilibrium_window (one-sided limits at equilibrium jumps)."""
        c = self.case
        phi, phi_dot, phi_ddot = serpenoid(c.omega * times[:, None], c.omega, c.alpha, c.T,
                                           c.links)
        t_eq = np.clip(times, *window)
        if np.array_equal(t_eq, times):
            shape, shape_dot = phi, phi_dot
        else:
            shape, shape_dot, _ = serpenoid(c.omega * t_eq[:, None], c.omega, c.alpha, c.T,
                                            c.links)
        p, tau_hat, solved = self.solver.solve_path(shape, mask, shape_dot)
        for i in np.flatnonzero(~solved):  # the shape cannot stand: the lifted links drop
            self.infeasible += 1
            eq = self.solver.solve(shape[i], np.ones(c.links, dtype=bool))
            p[i], tau_hat[i] = eq.p, eq.tau_hat
        c_x, c_y, c_theta = coefficients(c.friction, p[:, None, :], self.c_xo, self.c_yo,
                                         self.robot.l)
        return {"refs": np.stack((phi, phi_dot, phi_ddot), axis=1), "p": p, "tau_hat": tau_hat,
                "c_x": c_x, "c_y": c_y, "c_theta": c_theta}


def _contact(data: dict[str, np.ndarray], i: int, case: Case) -> Contact:
    """The friction of stage time i of the stage data."""
    return Contact(data["p"][i], data["c_x"][i], data["c_y"][i], data["c_theta"][i],
                   case.friction, case.slip_speed)


def _stage_times(t0: float, h: float, first: int, count: int, t_last: float
                 ) -> tuple[np.ndarray, np.ndarray]:
    """The distinct stage times of RK4 steps first..first+count-1 of a piece from t0, and the
    index of each step's four stages among them. Index 0 is t_last, the last time already
    worked out (a step starts where the previous one ended unless rounding parts them)."""
    a = t0 + np.arange(first, first + count) * h
    b, c = a + 0.5 * h, a + h
    new_a = np.concatenate(([a[0] != t_last], a[1:] != c[:-1]))
    start = 1 + np.concatenate(([0], np.cumsum(2 + new_a)[:-1]))
    ia = np.where(new_a, start, start - 1)
    ib = start + new_a
    times = np.empty(1 + int(np.sum(2 + new_a)))
    times[0] = t_last
    times[ia[new_a]] = a[new_a]
    times[ib], times[ib + 1] = b, c
    return times, np.stack((ia, ib, ib, ib + 1), axis=1).astype(np.intp)


def initial_state(case: Case) -> np.ndarray:
    """[q, q_dot, yaw work, yaw heat, pitch heat] at t = 0: q(0) = [0, 0, alpha, phi(0)],
    phi_dot(0) from eq 54, and the base velocity that leaves the CM at rest with zero angular
    momentum (sec V.A). The energies are the terms of eq 41 per joint (energy.JointEnergies)."""
    n = case.links
    phi, phi_dot, _ = serpenoid(0.0, case.omega, case.alpha, case.T, n)
    q = np.concatenate(([0.0, 0.0, case.alpha], phi))
    w_dot = base_velocity_at_rest(q, phi_dot, case.robot)
    return np.concatenate((q, w_dot, phi_dot, np.zeros(3 * (n - 1))))


def simulate(case: Case, record: bool = False, solver: EquilibriumSolver | None = None,
             y0: np.ndarray | None = None) -> Result:
    """Integrate one case over case.periods gait periods (from ``y0``, default sec V.A)."""
    return simulate_batch([case], record, solver, y0)[0]


def simulate_batch(cases: Sequence[Case], record: bool = False,
                   solver: EquilibriumSolver | None = None,
                   y0: np.ndarray | None = None) -> list[Result]:
    """Integrate cases that differ only in their friction coefficients (c_xo, c_yo) together
    (one law and slip speed).

    They share the serpenoid, the grounding pattern and so every equilibrium: one solve per stage
    time serves the whole batch, and the dynamics run on a stack of states. The step is the
    smallest any member needs, so each result is the one `simulate` converges to.
    """
    case = cases[0]
    shared = _kinematics(case)
    if any(_kinematics(other) != shared for other in cases[1:]):
        raise ValueError("simulate_batch: cases must differ in c_xo, c_yo only")
    robot = case.robot
    k, n2 = robot.n - 1, robot.n + 2
    solver = solver or EquilibriumSolver(robot.n, robot.m, robot.l, robot.g)
    stages = _Stages(cases, solver)
    dyn = dynamics_of(robot, case.friction, case.slip_speed)  # the law, once per run
    steppers = ([SetValuedCoulomb(dyn, robot) if case.integrator == "set-valued"
                 else ImplicitCoulomb(dyn, robot, case.slip_speed) for _ in cases]
                if case.implicit else [])  # the integrator, once per run
    full = initial_state(case) if y0 is None else np.asarray(y0, dtype=float)
    y = np.tile(full[:2 * n2], (len(cases), 1))
    # eq 41, integrated per joint and per term: yaw work, yaw heat, pitch heat
    e_work, e_heat, e_pitch = (np.tile(full[2 * n2 + j * k:2 * n2 + (j + 1) * k],
                                       (len(cases), 1)) for j in range(3))
    h_max = case.h_max
    series: dict[str, list] = {key: [] for key in ("t", "q", "q_dot", "tau", "tau_hat", "p",
                                                   "mask")}
    steps = 0
    cm_start = [center_of_mass_of_state(row, robot) for row in y]
    bp = case.breakpoints()
    for t0, t1 in zip(bp[:-1], bp[1:], strict=True):
        mask = case.mask(t0 + INTERIOR * (t1 - t0))
        window = case.equilibrium_window(t0, t1)  # one-sided limits at equilibrium jumps
        last = stages.at(np.array([t0]), mask, window)
        if case.implicit:  # the Coulomb friction implicit: no friction cap on the step
            n_sub = max(1, int(np.ceil((t1 - t0) / h_max - 1e-9)))
            taus, rates, tau_hat, states, last = _implicit_piece(
                steppers, stages, y, t0, t1, n_sub, mask, window, record)
            h = (t1 - t0) / n_sub
            # eq 41 on the substeps (midpoint rule), extrapolated as the states (eq I4)
            e_work += extrapolated_integral(mechanical_power(taus, rates), h)
            e_heat += extrapolated_integral(yaw_heat_power(taus), h)
            e_pitch += extrapolated_integral(pitch_power(tau_hat), h)
            if record:
                tau_mean = taus[:, 1] + taus[:, 2] - taus[:, 0]  # the step's, eq I4
                for i in range(n_sub):
                    for key, v in (("t", t0 + i * h), ("q", states[i, :, :n2].copy()),
                                   ("q_dot", states[i, :, n2:].copy()), ("tau", tau_mean[i]),
                                   ("tau_hat", tau_hat[i]), ("p", last["p"][i]),
                                   ("mask", mask)):
                        series[key].append(v)
            last = {key: v[-1:] for key, v in last.items()}
            steps += n_sub
            continue
        h_cap = max_stable_step(_contact(last, 0, case), robot.m)  # the stiffest environment
        n_sub = max(1, int(np.ceil((t1 - t0) / min(h_max, h_cap) - 1e-9)))
        h = (t1 - t0) / n_sub
        t_last = t0
        for first in range(0, n_sub, BLOCK):
            count = min(BLOCK, n_sub - first)
            times, index = _stage_times(t0, h, first, count, t_last)
            data = stages.at(times[1:], mask, window)
            data = {key: np.concatenate((last[key][-1:], v)) for key, v in data.items()}
            taus = np.empty((count, 4, len(cases), k))
            rates = np.empty_like(taus)
            states = np.empty((count if record else 0, len(cases), 2 * n2))
            rk4_steps(dyn, y, h, count, data["refs"], index, 0.0, 0.0, data["c_x"],
                      data["c_y"], data["c_theta"], taus, rates, states)
            e_work += rk4_weights(mechanical_power(taus, rates), h)  # eq 41
            e_heat += rk4_weights(yaw_heat_power(taus), h)
            e_pitch += rk4_weights(pitch_power(data["tau_hat"][index]), h)
            if record:
                _record(series, times[index[:, 0]], states, taus[:, 0], data, index[:, 0],
                        mask, n2)
            last, t_last = data, times[-1]
            steps += count
    if record and case.implicit:  # the end state; its torque is the last step's
        for key, v in (("t", case.t_end), ("q", y[:, :n2].copy()), ("q_dot", y[:, n2:].copy()),
                       ("tau", series["tau"][-1]), ("tau_hat", series["tau_hat"][-1]),
                       ("p", series["p"][-1]), ("mask", mask)):
            series[key].append(v)
    elif record:
        _, tau = closed_loop(y, tuple(last["refs"][-1]), _contact(last, -1, case), robot)
        _record(series, np.array([case.t_end]), y[None], tau[None], last, np.array([-1]), mask,
                n2)
    return [make_result(c, np.concatenate((y[b], e_work[b], e_heat[b], e_pitch[b])), cm_start[b],
                        steps,
                        stages.infeasible,
                        {key: np.array([v[b] if key in _PER_ENV else v for v in vs])
                         for key, vs in series.items()} if record else {})
            for b, c in enumerate(cases)]


_PER_ENV = ("q", "q_dot", "tau")


def _implicit_piece(steppers: list[ImplicitCoulomb], stages: _Stages, y: np.ndarray, t0: float,
                    t1: float, n_sub: int, mask: np.ndarray, window: tuple[float, float],
                    record: bool) -> tuple:
    """n_sub implicit steps (physics.implicit, eqs I1-I4) over the piece [t0, t1] from the
    states y (B, 2n+4), updated in place. The joints follow the reference exactly
    (phi = phi_ref + a + b t, eq 52 with k_p = k_d = 0, a and b the state's offsets from it at
    t0); each step's three backward-Euler substeps take the friction and the pitch torques of
    their midpoints (t + h/2, t + h/4, t + 3h/4). Returns the substeps' torques tau (n_sub, 3,
    B, n-1), the joint rates at their midpoints (same shape), tau_hat (n_sub, 3, n-1), the
    states at the steps' starts (n_sub, B, 2n+4; empty unless recorded) and the stage data of
    the midpoints t + h/2 (for the record)."""
    c = stages.case
    n2 = c.links + 2
    h = (t1 - t0) / n_sub
    times = t0 + 0.25 * h * np.arange(4 * n_sub + 1)
    times[-1] = t1
    phi, phi_dot, _ = serpenoid(c.omega * times[:, None], c.omega, c.alpha, c.T, c.links)
    inner = np.arange(4 * n_sub).reshape(n_sub, 4)[:, [2, 1, 3]]  # t + h/2, h/4, 3h/4
    data = stages.at(times[inner.ravel()], mask, window)
    data = {key: v.reshape((n_sub, 3) + v.shape[1:]) for key, v in data.items()}
    B = y.shape[0]
    taus = np.empty((n_sub, 3, B, c.links - 1))
    rates = np.empty_like(taus)
    states = np.empty((n_sub if record else 0, B, 2 * n2))
    for b, stepper in enumerate(steppers):
        a = y[b, 3:n2] - phi[0]  # offsets from the reference (zero from sec V.A's start)
        rate = y[b, n2 + 3:] - phi_dot[0]
        cx, cy, ct = (np.ascontiguousarray(data[key][:, :, b])
                      for key in ("c_x", "c_y", "c_theta"))
        q, q_dot = y[b, :n2].copy(), y[b, n2:].copy()
        for i in range(n_sub):
            if record:
                states[i, b, :n2], states[i, b, n2:] = q, q_dot
            j = 4 * i + np.arange(1, 5)
            q, q_dot, taus[i, :, b] = stepper.step(
                q, q_dot, h, phi[j] + a + rate[None] * (times[j, None] - t0),
                phi_dot[j[1::2]] + rate, cx[i], cy[i], ct[i])
            rates[i, :, b] = phi_dot[inner[i]] + rate
        y[b, :n2], y[b, n2:] = q, q_dot
    mid = {key: v[:, 0] for key, v in data.items()}
    return taus, rates, data["tau_hat"], states, mid


def _kinematics(case: Case) -> tuple:
    """Every field of a case but its friction (c_xo, c_yo)."""
    return tuple(getattr(case, f.name) for f in fields(case) if f.name not in ("c_xo", "c_yo"))


def _record(series: dict[str, list], t: np.ndarray, states: np.ndarray, tau: np.ndarray,
            data: dict[str, np.ndarray], index: np.ndarray, mask: np.ndarray, n2: int) -> None:
    """Append the states at the starts of steps (times t) and what held there."""
    for i in range(t.size):
        series["t"].append(float(t[i]))
        series["q"].append(states[i, :, :n2].copy())
        series["q_dot"].append(states[i, :, n2:2 * n2].copy())
        series["tau"].append(tau[i])
        series["tau_hat"].append(data["tau_hat"][index[i]])
        series["p"].append(data["p"][index[i]])
        series["mask"].append(mask)


def simulate_summary(
    gait: str,
    alpha: float,
    omega: float,
    c_xo: float,
    c_yo: float,
    T: float = 2.0,
    links: int = 16,
    periods: float = 2.1,
    end_links: str = "serpenoid",
    energy_reading: str = "joint",
    friction: str = DEFAULT_LAW,
    slip_speed: float = SLIP_SPEED,
    integrator: str | None = None,
    steps_per_period: int | None = None,
) -> dict:
    """The `simulate --json` figures of one case (used by sweeps; integrator and steps per
    period None: the law's, Case)."""
    case = Case(gait, alpha, omega, c_xo, c_yo, T=T, links=links, periods=periods,
                end_links=end_links, energy_reading=energy_reading, friction=friction,
                slip_speed=slip_speed, integrator=integrator,
                steps_per_period=steps_per_period)
    return simulate(case).summary()


def simulate_summaries(batch: Sequence[dict]) -> list[dict]:
    """The `simulate --json` figures of cases that differ in friction only (one batch)."""
    return [r.summary() for r in simulate_batch([Case(**kw) for kw in batch])]
