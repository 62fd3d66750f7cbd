"""Offline simulation of one gait: the serpenoid driven through the computed-torque law, with
normal forces from the vertical equilibrium and the DC-motor energy model.

The yaw joints follow eq 54 exactly (phi_ddot = u, eq 52, from a state on the reference). The
grounding mask switches at closed-form phases; the integration is split there and each piece is
integrated with classical RK4 on equal sub-steps.
"""

from collections.abc import Sequence
from dataclasses import asdict

import numpy as np
from snake_sim.dynamics import base_velocity_at_rest
from snake_sim.integrator import rk4_step
from snake_sim.statics import EquilibriumSolver
from snake_sim.tracking import Contact, closed_loop, max_stable_step

from snake_gait_controller.case import STEPS_PER_PERIOD, Case
from snake_gait_controller.energy import pitch_power, yaw_power
from snake_gait_controller.result import Result, center_of_mass_of_state, make_result
from snake_gait_controller.serpenoid import serpenoid

__all__ = ["STEPS_PER_PERIOD", "Case", "Result", "initial_state", "simulate", "simulate_batch",
           "simulate_summary", "simulate_summaries"]

INTERIOR = np.sqrt(2.0) - 1.0  # where a piece's mask is read: off the symmetric touch points


class _StageCache:
    """Everything at one time that does not depend on the state: the serpenoid reference, the
    equilibrium and the friction of every environment of the batch. RK4 asks for each stage
    time twice."""

    def __init__(self, cases: Sequence[Case], solver: EquilibriumSolver) -> None:
        self.case, self.solver, self.robot = cases[0], solver, cases[0].robot
        self.c_xo = np.array([[c.c_xo] for c in cases])  # (B, 1)
        self.c_yo = np.array([[c.c_yo] for c in cases])
        self.t: float | None = None
        self.mask: np.ndarray | None = None
        self.infeasible = 0

    def at(self, t: float, mask: np.ndarray, t_eq: float | None = None) -> "_StageCache":
        """The stage at time t; the equilibrium is solved for the shape at t_eq (default t),
        the stage time clipped into its piece's Case.equilibrium_window."""
        if t != self.t or mask is not self.mask:
            c = self.case
            self.t, self.mask = t, mask
            self.reference = serpenoid(c.omega * t, c.omega, c.alpha, c.T, c.links)
            shape = (self.reference if t_eq is None or t_eq == t
                     else serpenoid(c.omega * t_eq, c.omega, c.alpha, c.T, c.links))
            eq = self.solver.solve(shape[0], mask, shape[1])
            if not eq.solved:  # the shape cannot stand: the lifted links drop (all grounded)
                self.infeasible += 1
                eq = self.solver.solve(shape[0], np.ones(c.links, dtype=bool))
            self.tau_hat = eq.tau_hat
            self.contact = Contact.from_normal_forces(eq.p, self.c_xo, self.c_yo, self.robot.l)
            self.pitch_power = np.broadcast_to(pitch_power(eq.tau_hat),
                                               (self.c_xo.shape[0], c.links - 1))
        return self

    def derivative(self, y: np.ndarray) -> np.ndarray:
        """d/dt of [q, q_dot, e_yaw, e_pitch], one row per environment."""
        n2 = 2 * (self.robot.n + 2)
        dy, tau = closed_loop(y[:, :n2], self.reference, self.contact, self.robot)  # eqs 50-52
        return np.concatenate((dy, yaw_power(tau, y[:, n2 - self.robot.n + 1:n2]),
                               self.pitch_power), axis=1)


def initial_state(case: Case) -> np.ndarray:
    """[q, q_dot, e_yaw, e_pitch] at t = 0: q(0) = [0, 0, alpha, phi(0)], phi_dot(0) from eq 54,
    and the base velocity that leaves the CM at rest with zero angular momentum (sec V.A)."""
    n = case.links
    phi, phi_dot, _ = serpenoid(0.0, case.omega, case.alpha, case.T, n)
    q = np.concatenate(([0.0, 0.0, case.alpha], phi))
    w_dot = base_velocity_at_rest(q, phi_dot, case.robot)
    return np.concatenate((q, w_dot, phi_dot, np.zeros(2 * (n - 1))))


def simulate(case: Case, record: bool = False, solver: EquilibriumSolver | None = None,
             y0: np.ndarray | None = None) -> Result:
    """Integrate one case over case.periods gait periods (from ``y0``, default sec V.A)."""
    return simulate_batch([case], record, solver, y0)[0]


def simulate_batch(cases: Sequence[Case], record: bool = False,
                   solver: EquilibriumSolver | None = None,
                   y0: np.ndarray | None = None) -> list[Result]:
    """Integrate cases that differ only in friction (c_xo, c_yo) together.

    They share the serpenoid, the grounding pattern and so every equilibrium: one solve per stage
    time serves the whole batch, and the dynamics run on a stack of states. The step is the
    smallest any member needs, so each result is the one `simulate` converges to.
    """
    case = cases[0]
    shared = {**asdict(case), "c_xo": 0.0, "c_yo": 0.0}
    for other in cases[1:]:
        if {**asdict(other), "c_xo": 0.0, "c_yo": 0.0} != shared:
            raise ValueError("simulate_batch: cases must differ in c_xo, c_yo only")
    robot = case.robot
    solver = solver or EquilibriumSolver(robot.n, robot.m, robot.l, robot.g)
    stage = _StageCache(cases, solver)
    y = np.tile(initial_state(case) if y0 is None else y0, (len(cases), 1))
    h_max = 2.0 * np.pi / case.omega / case.steps_per_period
    series: dict[str, list] = {k: [] for k in ("t", "q", "q_dot", "tau", "tau_hat", "p", "mask")}
    steps = 0
    cm_start = [center_of_mass_of_state(row, robot) for row in y]
    bp = case.breakpoints()
    for t0, t1 in zip(bp[:-1], bp[1:], strict=True):
        mask = case.mask(t0 + INTERIOR * (t1 - t0))
        lo, hi = case.equilibrium_window(t0, t1)  # one-sided limits at equilibrium jumps

        def at(t: float, mask: np.ndarray = mask, lo: float = lo, hi: float = hi) -> _StageCache:
            return stage.at(t, mask, min(max(t, lo), hi))

        def f(t: float, y: np.ndarray, at=at) -> np.ndarray:
            return at(t).derivative(y)

        h_cap = max_stable_step(at(t0).contact, robot.m)  # stiffest environment
        n_sub = max(1, int(np.ceil((t1 - t0) / min(h_max, h_cap) - 1e-9)))
        h = (t1 - t0) / n_sub
        for k in range(n_sub):
            if record:
                _record(series, t0 + k * h, y, at(t0 + k * h))
            y = rk4_step(f, t0 + k * h, y, h)
            steps += 1
    if record:
        _record(series, case.t_end, y, stage)
    return [make_result(c, y[b], cm_start[b], steps, stage.infeasible,
                    {k: np.array([v[b] if k in _PER_ENV else v for v in vs])
                     for k, vs in series.items()} if record else {})
            for b, c in enumerate(cases)]


_PER_ENV = ("q", "q_dot", "tau")


def _record(series: dict[str, list], t: float, y: np.ndarray, stage: _StageCache) -> None:
    n2 = stage.robot.n + 2
    _, tau = closed_loop(y[:, :2 * n2], stage.reference, stage.contact, stage.robot)
    series["t"].append(t)
    series["q"].append(y[:, :n2].copy())
    series["q_dot"].append(y[:, n2:2 * n2].copy())
    series["tau"].append(tau)
    series["tau_hat"].append(stage.tau_hat)
    series["p"].append(stage.contact.p)
    series["mask"].append(stage.mask)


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
) -> dict:
    """The `simulate --json` figures of one case (used by sweeps)."""
    case = Case(gait, alpha, omega, c_xo, c_yo, T=T, links=links, periods=periods,
                end_links=end_links)
    return simulate(case).summary()


def simulate_summaries(batch: Sequence[dict]) -> list[dict]:
    """The `simulate --json` figures of cases that differ in friction only (one batch)."""
    return [r.summary() for r in simulate_batch([Case(**kw) for kw in batch])]
