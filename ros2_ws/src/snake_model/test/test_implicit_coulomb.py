"""Implicit Coulomb stepping (snake_model.physics.implicit) against what must hold: a body
pushed over the ground stops as Coulomb's law says, the slips it uses are the links'
velocities, it agrees with explicit RK4 where both are valid and converges at first order in
the step, the yaw work balances friction dissipation plus kinetic energy, and its budget is
bounded a priori while RK4's would not be."""

import math

import numpy as np
import pytest
from _link_velocities import link_slips
from snake_model.engine.case import Case
from snake_model.engine.simulation import simulate, simulate_batch
from snake_model.physics.dynamics import dynamics_of, equations_of_motion
from snake_model.physics.friction import coulomb_coefficients
from snake_model.physics.implicit import ImplicitCoulomb, slip_map
from snake_model.physics.kinematics import link_angles, link_positions
from snake_model.physics.robot import Robot

MU_X, MU_Y = 0.1, 0.5
FIGURES = ("speed", "efficiency", "E_yaw", "E_pitch")


# ------------------------------------------------------------ a pushed body, worked by hand

def _slide(direction: np.ndarray, mu: float, eps: float, h: float, t_end: float):
    """The straight robot (all links grounded, p = m g each, no joint motion) launched at
    0.5 m/s in ``direction`` (world frame, the body along x): the head's velocity and
    position after each step."""
    robot = Robot()
    n = robot.n
    p = np.full(n, robot.m * robot.g)
    cx, cy, ct = (np.tile(a, (3, 1)) for a in coulomb_coefficients(p, MU_X, MU_Y, robot.l))
    stepper = ImplicitCoulomb(dynamics_of(robot, "coulomb", eps), robot, eps)
    q, q_dot = np.zeros(n + 2), np.zeros(n + 2)
    q_dot[:2] = 0.5 * direction
    out = []
    for _ in range(int(round(t_end / h))):
        q, q_dot, tau = stepper.step(q, q_dot, h, np.zeros((4, n - 1)), np.zeros((2, n - 1)),
                                     cx, cy, ct)
        out.append((q_dot[:3].copy(), q[:3].copy(), tau))
    return out, robot


@pytest.mark.parametrize("direction,mu", [((1.0, 0.0), MU_X), ((0.0, -1.0), MU_Y)],
                         ids=["along", "across"])
def test_a_pushed_straight_body_decelerates_at_mu_g_and_stops_at_v0_over_mu_g(direction, mu):
    """Along the body the force is mu_x m g per link, across it mu_y m g: the body slows at
    mu g, stops at t = v0 / (mu g) after v0^2 / (2 mu g), then sticks (no creep beyond the
    slip speed), without turning."""
    eps, h, v0 = 1e-7, 1e-3, 0.5
    d = np.array(direction)
    t_stop = v0 / (mu * 9.81)
    out, robot = _slide(d, mu, eps, h, 1.5 * t_stop)
    speeds = np.array([float(v[:2] @ d) for v, _, _ in out])
    t = h * np.arange(1, len(out) + 1)
    sliding = t < t_stop - h
    np.testing.assert_allclose(speeds[sliding], v0 - mu * robot.g * t[sliding], atol=1e-9)
    stopped = t > t_stop + h
    assert np.all(np.abs(speeds[stopped]) < 10 * eps)
    travelled = float(out[-1][1][:2] @ d)
    assert travelled == pytest.approx(v0**2 / (2 * mu * robot.g), abs=v0 * h)
    assert max(abs(v[2]) for v, _, _ in out) < 1e-9  # no turn
    np.testing.assert_allclose([float(v[:2] @ np.array([d[1], -d[0]])) for v, _, _ in out], 0.0,
                               atol=1e-9)  # no drift across the push


def test_slip_map_gives_the_links_velocities_along_across_and_at_the_tip():
    """G q_dot against the links' velocities by a central difference of their positions
    (eq 5) and angles (eq 31), projected on each link's own axes."""
    robot = Robot(n=6)
    rng = np.random.default_rng(3)
    q, q_dot = rng.normal(size=8), rng.normal(size=8)
    G = slip_map(q, robot)
    dt = 1e-6

    def pos(x):
        theta = link_angles(x[2], x[3:])
        return np.array(link_positions(x[0], x[1], theta, robot.l)), theta

    (p1, _), (p0, _) = pos(q + dt * q_dot), pos(q - dt * q_dot)
    vel = (p1 - p0) / (2 * dt)
    theta = link_angles(q[2], q[3:])
    w = (pos(q + dt * q_dot)[1] - pos(q - dt * q_dot)[1]) / (2 * dt)
    along = np.cos(theta) * vel[0] + np.sin(theta) * vel[1]
    across = np.cos(theta) * vel[1] - np.sin(theta) * vel[0]
    np.testing.assert_allclose(G @ q_dot, np.concatenate((along, across, robot.l * w)),
                               rtol=1e-7, atol=1e-9)


# ------------------------------------------------------------------ against RK4, in h

def _figures(res) -> np.ndarray:
    return np.array([getattr(res, f) for f in FIGURES])


@pytest.fixture(scope="module")
def rk4_sidewinding():
    """Sidewinding (lifts, so E_pitch and changing contacts), half a period at epsilon 1e-2,
    where RK4's step is small enough to be exact to many digits."""
    return _figures(simulate(Case("sidewinding", 0.9, 5.0, MU_X, MU_Y, periods=0.5,
                                  friction="coulomb", slip_speed=1e-2, integrator="rk4")))


def _implicit(steps: int, gait: str = "sidewinding", eps: float = 1e-2, periods: float = 0.5,
              record: bool = False):
    return simulate(Case(gait, 0.9, 5.0, MU_X, MU_Y, periods=periods, friction="coulomb",
                         slip_speed=eps, integrator="implicit", steps_per_period=steps),
                    record=record)


def test_implicit_agrees_with_rk4_where_both_are_valid(rk4_sidewinding):
    """At epsilon 1e-2 both integrate the same regularised law (RK4 at its friction-bound
    step, exact to many digits): the implicit figures at T/256 (a step several times RK4's)
    are within 2e-3 of RK4's, lifts and touch-downs included."""
    got = _figures(_implicit(256))
    np.testing.assert_allclose(got, rk4_sidewinding, rtol=2e-3)


def test_implicit_converges_at_second_order_in_the_step():
    """Lateral undulation (no contact switches) at epsilon 1e-2: each halving of the step
    divides the distance to RK4's figures by about 4 (3 to 6 allowed): the extrapolated
    backward Euler (eq I4) is second order where the motion is smooth; plain backward Euler
    would give 2."""
    kw = {"periods": 0.5, "friction": "coulomb", "slip_speed": 1e-2}
    rk4 = simulate(Case("lateral_undulation", 0.9, 5.0, MU_X, MU_Y, integrator="rk4", **kw))
    want = np.array([rk4.speed, rk4.efficiency, rk4.E_yaw])
    errs = []
    for n in (64, 128, 256):
        r = simulate(Case("lateral_undulation", 0.9, 5.0, MU_X, MU_Y, integrator="implicit",
                          steps_per_period=n, **kw))
        errs.append(np.abs(np.array([r.speed, r.efficiency, r.E_yaw]) - want))
    errs = np.array(errs)
    ratios = errs[:-1] / errs[1:]
    assert np.all((ratios > 3.0) & (ratios < 6.0)), ratios


# -------------------------------------------------------------------------- power balance

def _dissipation(q, q_dot, p, eps, l):
    """sum_i (-F_i . v_i - T_i w_i) of eqs C1-C2 with the link velocities of eq 9 written out
    here."""
    v_par, v_perp, w = link_slips(q, q_dot, l)
    return float(np.sum(MU_X * p * v_par * np.tanh(v_par / eps)
                        + MU_Y * p * v_perp * np.tanh(v_perp / eps)
                        + p * l * MU_X / 2 * w * np.tanh(l * w / eps)))


def _balance(steps: int, eps: float) -> tuple[float, float]:
    res = _implicit(steps, "lateral_undulation", eps, periods=1.0, record=True)
    s, case = res.series, res.case
    t, q, qd, tau, p = s["t"], s["q"], s["q_dot"], s["tau"], s["p"]
    n, robot = case.links, case.robot
    dt = np.diff(t)
    phi_dot_mid = 0.5 * (qd[:-1, 3:] + qd[1:, 3:])
    work = float(np.sum(dt * np.einsum("ij,ij->i", tau[:-1], phi_dot_mid)))
    diss = np.array([_dissipation(q[i], qd[i], p[i], eps, robot.l) for i in range(t.size)])
    lost = float(np.trapezoid(diss, t))
    ke = [0.5 * qd[i] @ equations_of_motion(q[i], qd[i], np.zeros(n), np.zeros(n),
                                            np.zeros(n), robot)[0] @ qd[i] for i in (0, -1)]
    return work - lost - (ke[1] - ke[0]), lost


def test_power_balance_over_a_whole_run_at_a_tiny_slip_speed():
    """Lateral undulation (every link grounded, p = m g), one period at epsilon 1e-6, a
    slip speed RK4 could not afford (its step would be 4e-7 s, the implicit one T/256 = 5e-3 s
    and T/512): the work of the yaw torques equals the friction dissipation plus the change of
    kinetic energy, each side integrated here from the recorded states, to 1e-4 of the
    dissipated energy, and closer at the finer step."""
    r1, lost1 = _balance(256, 1e-6)
    r2, lost2 = _balance(512, 1e-6)
    assert lost1 > 0.0 and lost2 > 0.0
    assert abs(r1) < 1e-4 * lost1 and abs(r2) < 1e-4 * lost2, (r1 / lost1, r2 / lost2)
    assert abs(r2) < abs(r1), (r1 / lost1, r2 / lost2)


# ---------------------------------------------------------------------- selection, budget

def test_implicit_is_coulomb_only_and_named_in_errors():
    with pytest.raises(ValueError, match="integrator must be one of rk4, implicit"):
        Case("lateral_undulation", 0.5, 5.0, 0.1, 0.5, friction="coulomb", integrator="euler")
    with pytest.raises(ValueError, match="for friction 'coulomb' only"):
        Case("lateral_undulation", 0.5, 5.0, 0.1, 0.5, integrator="implicit")


def test_the_implicit_budget_does_not_grow_with_one_over_epsilon():
    """At epsilon 1e-7 RK4's a-priori step count exceeds its budget (the case is refused),
    the implicit one is the step rule's alone, and a run takes no more steps than it."""
    with pytest.raises(ValueError, match="integration steps"):
        Case("sidewinding", 0.9, 5.0, MU_X, MU_Y, friction="coulomb", slip_speed=1e-7,
             integrator="rk4")
    a = Case("sidewinding", 0.9, 5.0, MU_X, MU_Y, periods=0.3, friction="coulomb",
             slip_speed=1e-7, integrator="implicit", steps_per_period=256)
    b = Case("sidewinding", 0.9, 5.0, MU_X, MU_Y, periods=0.3, friction="coulomb",
             slip_speed=1e-2, integrator="implicit", steps_per_period=256)
    assert a.max_steps() == b.max_steps() < 1000
    res = simulate(a)
    assert res.steps <= a.max_steps() and res.status == "ok"
    assert math.isfinite(res.E_yaw)


def test_a_batch_of_environments_gives_each_member_its_own_run():
    """simulate_batch with the implicit step: two environments together give the figures of
    each run alone, to the bit (one stepper per member, the same stage data)."""
    cases = [Case("sidewinding", 0.9, 5.0, c_xo, c_yo, periods=0.2, friction="coulomb",
                  slip_speed=1e-5, integrator="implicit", steps_per_period=128)
             for c_xo, c_yo in ((0.1, 0.5), (0.03, 0.3))]
    together = simulate_batch(cases)
    for case, res in zip(cases, together, strict=True):
        assert res.summary() == simulate(case).summary()
