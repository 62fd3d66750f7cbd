"""The set-valued Coulomb step (snake_model.physics.implicit: l1_qp, stuck_forces,
SetValuedCoulomb; docs/model.md "The epsilon -> 0 limit") against what must hold: a body at
rest under a force below mu p stays exactly at rest and one above it slips at (F - mu p) / m,
the convex solve meets its optimality conditions (checked by a linear program), a pushed body
stops exactly, undetermined stuck forces are split as each selection says, the regularised
law converges to it as epsilon -> 0, and the yaw work balances the dissipation."""

import numpy as np
import pytest
from _link_velocities import link_slips
from scipy.optimize import linprog
from snake_model.engine.case import Case
from snake_model.engine.simulation import simulate
from snake_model.physics.dynamics import dynamics_of, equations_of_motion
from snake_model.physics.friction import coulomb_coefficients
from snake_model.physics.implicit import SetValuedCoulomb, l1_qp, stuck_forces
from snake_model.physics.robot import Robot

MU_X, MU_Y = 0.1, 0.5
FIGURES = ("speed", "efficiency", "E_yaw")


# ----------------------------------------------------------- one mass, worked by hand

@pytest.mark.parametrize("ratio", [0.0, 0.5, 0.9, 0.999])
def test_a_mass_at_rest_under_a_force_below_mu_p_stays_exactly_at_rest(ratio):
    """Backward Euler of m v' = F - mu p sgn(v) from v = 0: the step minimises
    m / (2h) v^2 - F v + mu p |v|, whose minimiser is v = 0 exactly while |F| <= mu p (no creep:
    the regularised law would slip at epsilon atanh(F / mu p))."""
    m, h, mu_p = 2.0, 1e-3, 3.0
    for F in (ratio * mu_p, -ratio * mu_p):
        v, *_ = l1_qp(np.array([[m / h]]), np.array([-F]), np.array([[1.0]]), np.zeros(1),
                     np.array([mu_p]), np.array([0.3]))
        assert v[0] == 0.0 or abs(v[0]) < 1e-12


@pytest.mark.parametrize("ratio", [1.001, 1.5, 4.0])
def test_a_mass_pushed_above_mu_p_slips_at_f_minus_mu_p_over_m(ratio):
    """Above the bound the step's velocity is h (F - mu p) / m, the same sign as F."""
    m, h, mu_p = 2.0, 1e-3, 3.0
    for sign in (1.0, -1.0):
        F = sign * ratio * mu_p
        v, *_ = l1_qp(np.array([[m / h]]), np.array([-F]), np.array([[1.0]]), np.zeros(1),
                     np.array([mu_p]), np.array([0.0]))
        assert v[0] == pytest.approx(h * (F - sign * mu_p) / m, rel=1e-9, abs=1e-14)


def _certified(A, b, g, a, w, x, tol=1e-9) -> bool:
    """0 in the subdifferential at x: forces lambda_j = w_j sgn(slip_j) where it slips and
    some |lambda_j| <= w_j on the stuck components with A x + b + g^T lambda = 0 (a linear
    program's feasibility, scipy's HiGHS)."""
    s = g @ x + a
    Z = np.abs(s) <= tol
    r = -(A @ x + b + g[~Z].T @ (w[~Z] * np.sign(s[~Z])))
    if not Z.any():
        return bool(np.max(np.abs(r)) <= 1e-9)
    res = linprog(np.zeros(int(Z.sum())), A_eq=g[Z].T, b_eq=r,
                  bounds=list(zip(-w[Z], w[Z], strict=True)), method="highs")
    return res.status == 0


def test_the_convex_solve_meets_its_optimality_conditions_in_random_and_degenerate_cases():
    """Random strictly convex problems of three unknowns, a third of them degenerate (every
    slip row in one plane, the offsets zero: many kinks through one point, as the collinear
    grounded links of sinus-lifting), with kink offsets of both scales: each minimiser is
    certified by the linear program and no random nearby point is lower."""
    rng = np.random.default_rng(7)
    for trial in range(300):
        m = int(rng.integers(1, 20))
        L = rng.normal(size=(3, 3))
        A = L @ L.T + 0.1 * np.eye(3)
        g = rng.normal(size=(m, 3))
        a = rng.normal(size=m) * rng.choice([0.0, 1.0, 0.01], size=m)
        if trial % 3 == 0 and m > 4:
            g[:, 2] = g[:, 0] + g[:, 1]
            a[:] = 0.0
        w = rng.uniform(0.0, 2.0, m)
        b = rng.normal(size=3)
        x, it, _ = l1_qp(A, b, g, a, w, rng.normal(size=3))
        assert it < 200
        assert _certified(A, b, g, a, w, x), trial

        def f(y, A=A, b=b, g=g, a=a, w=w):
            return 0.5 * y @ A @ y + b @ y + np.sum(w * np.abs(g @ y + a))

        assert min(f(x + 1e-4 * rng.normal(size=3)) for _ in range(10)) >= f(x) - 1e-12


def test_undetermined_stuck_forces_are_split_as_each_selection_says():
    """Two stuck components of the same slip row (two links stuck side by side) must supply
    r together; the base equation fixes only the sum. The regularised limit gives
    lambda_j = w_j tanh(delta), in proportion to w_j; min-norm (least sum (lambda_j / w_j)^2)
    gives lambda_j = r w_j^2 / (w_1^2 + w_2^2)."""
    g = np.array([[1.0], [1.0]])
    w = np.array([1.0, 3.0])
    r = np.array([2.0])
    reg = stuck_forces(g, w, r, "regularised")
    np.testing.assert_allclose(reg, r[0] * w / w.sum(), rtol=1e-10)
    mn = stuck_forces(g, w, r, "min-norm")
    np.testing.assert_allclose(mn, r[0] * w**2 / np.sum(w**2), rtol=1e-10)


# ----------------------------------------------------------------------- the whole robot

def test_a_pushed_straight_body_stops_exactly_at_v0_over_mu_g():
    """The straight robot (all links grounded, p = m g, joints still) launched along its axis
    at 0.5 m/s: the set-valued step decelerates it at mu_x g to rounding, and from the step
    after v0 / (mu g) on it is at rest exactly (the regularised step creeps within epsilon)."""
    robot = Robot()
    n, h, v0 = robot.n, 1e-3, 0.5
    p = np.full(n, robot.m * robot.g)
    cx, cy, ct = (np.tile(a, (3, 1)) for a in coulomb_coefficients(p, MU_X, MU_Y, robot.l))
    stepper = SetValuedCoulomb(dynamics_of(robot, "coulomb", 1e-7), robot)
    q, q_dot = np.zeros(n + 2), np.zeros(n + 2)
    q_dot[0] = v0
    t_stop = v0 / (MU_X * robot.g)
    speeds = []
    for _ in range(int(1.5 * t_stop / h)):
        q, q_dot, _ = stepper.step(q, q_dot, h, np.zeros((4, n - 1)), np.zeros((2, n - 1)),
                                   cx, cy, ct)
        speeds.append(q_dot[:3].copy())
    speeds = np.array(speeds)
    t = h * np.arange(1, len(speeds) + 1)
    sliding = t < t_stop - h
    np.testing.assert_allclose(speeds[sliding, 0], v0 - MU_X * robot.g * t[sliding], atol=1e-12)
    assert np.all(np.abs(speeds[t > t_stop + h]) < 1e-13)
    assert np.all(np.abs(speeds[:, 1:]) < 1e-13)  # no drift across, no turn
    assert stepper.limit.uncertified == 0


def test_the_regularised_law_converges_to_the_set_valued_step():
    """Lateral undulation, half a period at T/128: the implicit step on tanh(v / epsilon) at
    epsilon 1e-5 .. 1e-8 approaches the set-valued step's figures. Speed at first order (each
    tenfold cut of epsilon cuts its distance by 4 to 20); the energies monotonically, at first
    order once epsilon is below the smallest slip of the limit's slipping components (the last
    decade), to within 1e-6."""
    kw = {"periods": 0.5, "friction": "coulomb", "steps_per_period": 128}
    lim = simulate(Case("lateral_undulation", 0.9, 5.0, MU_X, MU_Y, integrator="set-valued",
                        **kw))
    want = np.array([getattr(lim, f) for f in FIGURES])
    errs = []
    for eps in (1e-5, 1e-6, 1e-7, 1e-8):
        r = simulate(Case("lateral_undulation", 0.9, 5.0, MU_X, MU_Y, integrator="implicit",
                          slip_speed=eps, **kw))
        errs.append(np.abs(np.array([getattr(r, f) for f in FIGURES]) - want) / np.abs(want))
    errs = np.array(errs)
    ratios = errs[:-1] / errs[1:]
    assert np.all((ratios[:, 0] > 4.0) & (ratios[:, 0] < 20.0)), (errs, ratios)
    assert np.all(ratios > 1.0), (errs, ratios)
    assert np.all((ratios[-1] > 5.0) & (ratios[-1] < 20.0)), (errs, ratios)
    assert np.all(errs[-1] < 1e-6), errs


def _dissipation(q, q_dot, p, l):
    """sum_i mu p_i (|v_par| MU_X + |v_perp| MU_Y) + mu_theta p_i |w_i| l: the set-valued law's
    dissipation (eqs C1-C2 with sgn), the link velocities of eq 9 written out here."""
    v_par, v_perp, w = link_slips(q, q_dot, l)
    return float(np.sum(MU_X * p * np.abs(v_par) + MU_Y * p * np.abs(v_perp)
                        + p * l * MU_X / 2 * np.abs(w)))


def test_power_balance_of_the_set_valued_step():
    """Lateral undulation, one period at T/256 on the set-valued law: the work of the yaw
    torques equals the dry-friction dissipation plus the change of kinetic energy, each side
    integrated here from the recorded states, to 1e-4 of the dissipated energy."""
    res = simulate(Case("lateral_undulation", 0.9, 5.0, MU_X, MU_Y, periods=1.0,
                        friction="coulomb", integrator="set-valued", steps_per_period=256),
                   record=True)
    s, robot = res.series, res.case.robot
    t, q, qd, tau, p = s["t"], s["q"], s["q_dot"], s["tau"], s["p"]
    n = robot.n
    work = float(np.sum(np.diff(t) * np.einsum("ij,ij->i", tau[:-1],
                                               0.5 * (qd[:-1, 3:] + qd[1:, 3:]))))
    lost = float(np.trapezoid([_dissipation(q[i], qd[i], p[i], robot.l)
                               for i in range(t.size)], t))
    ke = [0.5 * qd[i] @ equations_of_motion(q[i], qd[i], np.zeros(n), np.zeros(n),
                                            np.zeros(n), robot)[0] @ qd[i] for i in (0, -1)]
    assert lost > 0.0
    assert abs(work - lost - (ke[1] - ke[0])) < 1e-4 * lost, (work, lost, ke)


def test_sinus_lifting_converges_in_epsilon_to_the_set_valued_step(monkeypatch):
    """Sinus-lifting, half a period at T/128, where the grounded links pass through collinear
    instants (their transverse and rotational slips all zero: stuck forces the base equations
    leave undetermined): the set-valued step meets such solves and certifies every solve; the
    regularised law's energies approach it slowly while epsilon is above the 3e-7 m/s slip of
    the nearly degenerate steps (1e-6, 1e-7: over 1e-3 away) and reach it at 1e-8 (within
    1e-5; docs/model.md, "Where sinus-lifting's slow approach lives"). Speed is within 1e-6 at
    every epsilon."""
    from snake_model.engine import simulation

    made = []
    real = simulation.SetValuedCoulomb
    monkeypatch.setattr(simulation, "SetValuedCoulomb",
                        lambda dyn, robot: made.append(real(dyn, robot)) or made[-1])
    kw = {"periods": 0.5, "friction": "coulomb", "steps_per_period": 128}
    lim = simulate(Case("sinus_lifting", 1.0, 5.0, MU_X, MU_Y, integrator="set-valued", **kw))
    assert made[0].limit.indeterminate > 0 and made[0].limit.uncertified == 0
    want = np.array([getattr(lim, f) for f in FIGURES])
    errs = np.array([np.abs(np.array([getattr(simulate(Case(
        "sinus_lifting", 1.0, 5.0, MU_X, MU_Y, integrator="implicit", slip_speed=eps, **kw)), f)
        for f in FIGURES]) - want) / np.abs(want) for eps in (1e-6, 1e-7, 1e-8)])
    assert np.all(errs[:, 0] < 1e-6), errs
    assert np.all(errs[:-1, 1:] > 1e-3) and np.all(errs[-1, 1:] < 1e-5), errs
    assert np.all(np.diff(errs[:, 1:], axis=0) < 0.0), errs
