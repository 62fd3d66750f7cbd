"""The dynamics kernel (dynamics.py), the closed loop (tracking.py), the friction laws
(friction.py), the kinematics, the robot and the environments, on small cases (five links, one
state) against truths worked out here, independently of the code under test:

- the link centres written out as a loop over the links (eq 5), their Jacobians by complex-step
  differentiation (exact to rounding), so H = J^T M J, the Coriolis term J^T M (dJ/dt) q_dot
  and the friction J^T F come from the positions alone;
- the friction forces of each law written out per link (sec V, eqs C1-C2);
- the computed torque and the base acceleration from those matrices by a dense solve;
- conservation laws (no friction: momentum and the power balance), a straight body sliding
  along itself decelerating at sum(c_x) v / (n m), hand-worked values.

Fast enough to run once per mutant of the physics group (make mutants), where the kernels run
as plain Python."""

import math

import numpy as np
import pytest
from _fresh_kernels import clear_kernel_caches
from snake_model.physics import dynamics as dyn_mod
from snake_model.physics.dynamics import (
    Dynamics,
    as_buffer,
    base_velocity_at_rest,
    computed_torque,
    dynamics_of,
    equations_of_motion,
    friction_bar,
    kinetic_energy,
)
from snake_model.physics.environments import ENVIRONMENTS, environment
from snake_model.physics.friction import (
    COULOMB,
    SLIP_SPEED,
    SLIP_SPEED_RANGE,
    VISCOUS,
    Friction,
    check_law,
    check_slip_speed,
    coefficients,
    coulomb_coefficients,
    friction_rate,
    viscous_coefficients,
)
from snake_model.physics.kinematics import (
    J_phi_theta,
    J_q_qbar,
    K_matrix,
    K_mean,
    center_of_mass,
    center_of_mass_velocity,
    joint_positions,
    link_angles,
    link_jacobians,
    link_positions,
    link_rates,
)
from snake_model.physics.robot import Robot
from snake_model.physics.tracking import STABILITY, Contact, closed_loop, max_stable_step

N = 5
ROBOT = Robot(n=N, m=0.3, l=0.04)


@pytest.fixture(autouse=True)
def _fresh_kernels():
    """Each test makes its own kernel objects and cached matrices (_fresh_kernels.py)."""
    clear_kernel_caches()
    yield


# ------------------------------------------------------------------ independent references

def centres(q, l):
    """Link centres and angles of the state q = [x_h, y_h, theta_1, phi], a loop over the
    links: the head at (x_h, y_h), each link 2 l long (eq 5 written out)."""
    n = len(q) - 2
    x, y, th = [], [], []
    hx, hy, a = q[0], q[1], q[2]
    for i in range(n):
        if i > 0:
            a = a + q[2 + i]
        c, s = np.cos(a), np.sin(a)
        x.append(hx + l * c)
        y.append(hy + l * s)
        th.append(a)
        hx, hy = hx + 2 * l * c, hy + 2 * l * s
    return np.array(x), np.array(y), np.array(th)


def jacobians(q, l):
    """d(x, y, theta)/dq of the link centres by complex step (exact to rounding)."""
    n2 = len(q)
    Jx, Jy, Jt = (np.empty((n2 - 2, n2)) for _ in range(3))
    for k in range(n2):
        z = np.array(q, dtype=complex)
        z[k] += 1e-30j
        x, y, t = centres(z, l)
        Jx[:, k], Jy[:, k], Jt[:, k] = x.imag / 1e-30, y.imag / 1e-30, t.imag / 1e-30
    return Jx, Jy, Jt


def inertia(q, robot):
    Jx, Jy, Jt = jacobians(q, robot.l)
    return robot.m * (Jx.T @ Jx + Jy.T @ Jy) + robot.J * Jt.T @ Jt


def coriolis(q, q_dot, robot):
    """J^T M a with a the link accelerations at q_ddot = 0: d^2/ds^2 of the centres along
    q + s q_dot (each link angle moves at its rate w, so cos(th + s w)'' = -w^2 cos th)."""
    Jx, Jy, Jt = jacobians(q, robot.l)
    _, _, th = centres(q, robot.l)
    w = Jt @ q_dot
    ax, ay = np.empty(robot.n), np.empty(robot.n)
    for i in range(robot.n):
        ax[i] = -robot.l * (2 * np.sum(np.cos(th[:i]) * w[:i] ** 2) + np.cos(th[i]) * w[i] ** 2)
        ay[i] = -robot.l * (2 * np.sum(np.sin(th[:i]) * w[:i] ** 2) + np.sin(th[i]) * w[i] ** 2)
    return robot.m * (Jx.T @ ax + Jy.T @ ay)


def friction_force(q, q_dot, c_x, c_y, c_t, robot, law="viscous", eps=1.0):
    """C q_dot of eq 32: minus the generalised friction force, the force on each link
    written out along and across it (sec V; eqs C1-C2 under Coulomb)."""
    Jx, Jy, Jt = jacobians(q, robot.l)
    _, _, th = centres(q, robot.l)
    vx, vy, w = Jx @ q_dot, Jy @ q_dot, Jt @ q_dot
    c, s = np.cos(th), np.sin(th)
    v_par, v_perp = c * vx + s * vy, -s * vx + c * vy
    if law == "viscous":
        f_par, f_perp, t = c_x * v_par, c_y * v_perp, c_t * w
    else:
        f_par = c_x * np.tanh(v_par / eps)
        f_perp = c_y * np.tanh(v_perp / eps)
        t = c_t * np.tanh(robot.l * w / eps)
    fx, fy = c * f_par - s * f_perp, s * f_par + c * f_perp  # resisting force, world frame
    return Jx.T @ fx + Jy.T @ fy + Jt.T @ t


def state(seed, robot=ROBOT):
    rng = np.random.default_rng(seed)
    q = np.concatenate((rng.uniform(-1, 1, 3), rng.uniform(-1.0, 1.0, robot.n - 1)))
    return q, rng.uniform(-1.5, 1.5, robot.n + 2)


def coeffs(seed, n=N):
    rng = np.random.default_rng(100 + seed)
    return rng.uniform(0.2, 1.0, n), rng.uniform(0.5, 3.0, n), rng.uniform(1e-4, 1e-3, n)


def torque_and_base(H, h, u):
    """phi_ddot = u: the first three rows of H q_ddot + h = [0, tau] give w_ddot, the rest tau."""
    w_ddot = np.linalg.solve(H[:3, :3], -(H[:3, 3:] @ u + h[:3]))
    return H[3:, :3] @ w_ddot + H[3:, 3:] @ u + h[3:], w_ddot


# ------------------------------------------------------------------------- dynamics terms

@pytest.mark.parametrize("law", ["viscous", "coulomb"])
def test_equations_of_motion_match_the_positions(law):
    """H, W q_dot and C q_dot of one state (five links, friction differing per link) equal
    J^T M J, J^T M (dJ/dt) q_dot and the friction of the law, from the positions alone."""
    q, q_dot = state(1)
    c_x, c_y, c_t = coeffs(1)
    eps = 0.3  # wide enough that tanh is far from both its limits
    H, W, C = equations_of_motion(q, q_dot, c_x, c_y, c_t, ROBOT, law, eps)
    np.testing.assert_allclose(H, inertia(q, ROBOT), rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(W, coriolis(q, q_dot, ROBOT), rtol=1e-11, atol=1e-14)
    np.testing.assert_allclose(C, friction_force(q, q_dot, c_x, c_y, c_t, ROBOT, law, eps),
                               rtol=1e-11, atol=1e-14)


def test_equations_of_motion_of_a_stack_are_those_of_each_row():
    """A stack of two states with their own friction rows gives each row's terms; q_dot and
    coefficients given once (1-D) serve every row."""
    (q0, qd0), (q1, _) = state(2), state(3)
    c = coeffs(2)
    H, W, C = equations_of_motion(np.stack((q0, q1)), qd0, *c, ROBOT)
    assert H.shape == (2, N + 2, N + 2) and W.shape == C.shape == (2, N + 2)
    for b, q in enumerate((q0, q1)):
        np.testing.assert_allclose(H[b], inertia(q, ROBOT), rtol=1e-12, atol=1e-15)
        np.testing.assert_allclose(W[b], coriolis(q, qd0, ROBOT), rtol=1e-11, atol=1e-14)
        np.testing.assert_allclose(C[b], friction_force(q, qd0, *c, ROBOT), rtol=1e-11,
                                   atol=1e-14)


def test_kinetic_energy_is_the_sum_over_the_links():
    q, q_dot = state(4)
    Jx, Jy, Jt = jacobians(q, ROBOT.l)
    vx, vy, w = Jx @ q_dot, Jy @ q_dot, Jt @ q_dot
    T = 0.5 * ROBOT.m * np.sum(vx**2 + vy**2) + 0.5 * ROBOT.J * np.sum(w**2)
    assert kinetic_energy(inertia(q, ROBOT), q_dot) == pytest.approx(T, rel=1e-14)
    H = equations_of_motion(q, q_dot, *np.zeros((3, N)), ROBOT)[0]
    assert kinetic_energy(H, q_dot) == pytest.approx(T, rel=1e-12)


def test_friction_bar_is_the_link_frame_friction():
    """friction_bar takes link angles and link rates (qbar): it equals the q-space friction
    at the state with those angles, pulled back through J_qqbar^-T (qbar = J_qqbar q)."""
    q, q_dot = state(5)
    c = coeffs(5)
    theta = centres(q, ROBOT.l)[2]
    Jqq = np.eye(N + 2)
    Jqq[2:, 2:] = np.tril(np.ones((N, N)))  # theta = cumsum of [theta_1, phi]
    qbar_dot = Jqq @ q_dot
    want = np.linalg.solve(Jqq.T, friction_force(q, q_dot, *c, ROBOT))
    got = friction_bar(theta, ROBOT.l, *c, qbar_dot)
    np.testing.assert_allclose(got, want, rtol=1e-11, atol=1e-14)
    eps = 0.2
    want_c = np.linalg.solve(Jqq.T, friction_force(q, q_dot, *c, ROBOT, "coulomb", eps))
    np.testing.assert_allclose(friction_bar(theta, ROBOT.l, *c, qbar_dot, "coulomb", eps),
                               want_c, rtol=1e-11, atol=1e-14)


# ------------------------------------------------------------------------ computed torque

def test_computed_torque_from_an_independent_matrix():
    q, q_dot = state(6)
    H = inertia(q, ROBOT)
    h = coriolis(q, q_dot, ROBOT) + friction_force(q, q_dot, *coeffs(6), ROBOT)
    u = np.linspace(-1.3, 0.7, N - 1)
    tau, w_ddot = computed_torque(H, 0.4 * h, 0.6 * h, u)
    want_tau, want_w = torque_and_base(H, h, u)
    np.testing.assert_allclose(w_ddot, want_w, rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(tau, want_tau, rtol=1e-10, atol=1e-12)


@pytest.mark.parametrize("law", ["viscous", "coulomb"])
def test_closed_loop_of_a_stack_tracks_with_gains(law):
    """dy/dt of two states, each with its own friction row, under u = phi_ddot_ref + k_d
    (phi_dot_ref - phi_dot) + k_p (phi_ref - phi): dq/dt = q_dot, phi_ddot = u, and the base
    acceleration and torques that satisfy eq 32 (dense solve on the independent matrices)."""
    eps = 0.5
    (q0, qd0), (q1, qd1) = state(7), state(8)
    rows = [coeffs(7), coeffs(8)]
    k_p, k_d = 3.0, 0.7
    ref = (np.linspace(-0.4, 0.5, N - 1), np.linspace(0.9, -0.2, N - 1),
           np.linspace(-2.0, 1.0, N - 1))
    p = np.ones(N)
    contact = Contact(p, *(np.stack([r[i] for r in rows]) for i in range(3)), law, eps)
    y = np.stack((np.concatenate((q0, qd0)), np.concatenate((q1, qd1))))
    dy, tau = closed_loop(y, ref, contact, ROBOT, k_p, k_d)
    assert dy.shape == (2, 2 * (N + 2)) and tau.shape == (2, N - 1)
    for b, (q, qd) in enumerate(((q0, qd0), (q1, qd1))):
        u = ref[2] + k_d * (ref[1] - qd[3:]) + k_p * (ref[0] - q[3:])
        H = inertia(q, ROBOT)
        h = coriolis(q, qd, ROBOT) + friction_force(q, qd, *rows[b], ROBOT, law, eps)
        want_tau, want_w = torque_and_base(H, h, u)
        np.testing.assert_allclose(dy[b, :N + 2], qd, rtol=0, atol=0)
        np.testing.assert_allclose(dy[b, N + 2:N + 5], want_w, rtol=1e-10, atol=1e-12)
        np.testing.assert_allclose(dy[b, N + 5:], u, rtol=1e-14, atol=1e-14)
        np.testing.assert_allclose(tau[b], want_tau, rtol=1e-10, atol=1e-12)
    # one state (1-D), and a state with trailing columns (they are ignored)
    d1, t1 = closed_loop(y[1], ref, Contact(p, *rows[1], law, eps), ROBOT, k_p, k_d)
    np.testing.assert_allclose(d1, dy[1], rtol=1e-14, atol=1e-14)
    np.testing.assert_allclose(t1, tau[1], rtol=1e-14, atol=1e-14)
    wide = np.concatenate((y, np.full((2, 3), 99.0)), axis=1)
    d2, _ = closed_loop(wide, ref, contact, ROBOT, k_p, k_d)
    np.testing.assert_allclose(d2, dy, rtol=1e-14, atol=1e-14)


def test_a_straight_body_sliding_along_itself_decelerates_at_sum_cx_v_over_nm():
    """Straight along x, sliding at v along x, joints still, zero reference: the friction
    along the body is -sum(c_x) v, no torque, no turn: x_ddot = -sum(c_x) v / (n m) and the
    joints need no torque."""
    v = 0.25
    c_x = np.array([0.1, 0.2, 0.3, 0.4, 0.5])
    c_y = np.full(N, 2.0)
    y = np.zeros(2 * (N + 2))
    y[N + 2] = v
    zero = np.zeros(N - 1)
    dy, tau = closed_loop(y, (zero, zero, zero), Contact(np.ones(N), c_x, c_y, 0.01 * c_x),
                          ROBOT)
    want = np.zeros(2 * (N + 2))
    want[0] = v
    want[N + 2] = -c_x.sum() * v / (N * ROBOT.m)
    np.testing.assert_allclose(dy, want, rtol=1e-13, atol=1e-15)
    np.testing.assert_allclose(tau, 0.0, atol=1e-15)


def test_a_straight_body_sliding_sideways_under_coulomb_friction():
    """Sideways at v >> eps under Coulomb friction: the force is sum(mu_y p) against the
    slip whatever v, so the centre of mass decelerates at sum(c_y) / (n m) (the links' c_y
    differ, so the body also turns: the CM from the head's and the links' accelerations,
    y_i'' = y_h'' + l (2 sum_{j<i} theta_j'' + theta_i'') on the x axis at rest)."""
    c_x, c_y = np.full(N, 0.1), np.array([0.5, 0.6, 0.7, 0.8, 0.9])
    zero = np.zeros(N - 1)
    for v in (0.5, -2.0):
        y = np.zeros(2 * (N + 2))
        y[N + 3] = v
        dy, _ = closed_loop(y, (zero, zero, zero),
                            Contact(np.ones(N), c_x, c_y, 0.01 * c_x, "coulomb", 1e-4), ROBOT)
        th_dd = np.cumsum(dy[N + 4:])
        y_links = [dy[N + 3] + ROBOT.l * (2 * th_dd[:i].sum() + th_dd[i]) for i in range(N)]
        assert np.mean(y_links) == pytest.approx(
            -math.copysign(c_y.sum(), v) / (N * ROBOT.m), rel=1e-12)
        assert dy[N + 2] == pytest.approx(0.0, abs=1e-13)
        np.testing.assert_allclose(dy[N + 5:], 0.0, atol=1e-13)
        assert abs(dy[N + 4]) > 1.0  # it turns


def test_default_gains_are_zero_exact_tracking_off_the_reference():
    """k_p = k_d = 0 by default: phi_ddot = phi_ddot_ref exactly (the paper's exact tracking,
    eq 52), even at a state off the reference."""
    q, qd = state(13)
    ref = (q[3:] + 0.3, qd[3:] - 0.4, np.linspace(-1.0, 1.0, N - 1))
    dy, _ = closed_loop(np.concatenate((q, qd)), ref, Contact(np.ones(N), *coeffs(13)), ROBOT)
    np.testing.assert_allclose(dy[N + 5:], ref[2], rtol=0, atol=1e-15)


def test_without_friction_power_and_momenta_balance():
    """No friction (every link lifted): the power of the yaw torques is dT/dt, and no
    external force or torque acts, so the linear and angular momenta are constant: sum m a_i
    = 0 and sum m (x a_y - y a_x) + J sum w_dot = 0, with the link accelerations J q_ddot
    plus the q_ddot = 0 part (d^2/ds^2 of the centres, as in coriolis)."""
    q, qd = state(9)
    zero = np.zeros(N)
    u = np.linspace(0.5, -0.5, N - 1)
    ref = (q[3:], qd[3:], u)  # on the reference: u = phi_ddot_ref
    dy, tau = closed_loop(np.concatenate((q, qd)), ref, Contact(zero, zero, zero, zero), ROBOT)
    q_ddot = dy[N + 2:]
    Jx, Jy, Jt = jacobians(q, ROBOT.l)
    x, y, th = centres(q, ROBOT.l)
    w = Jt @ qd
    ax_c = np.array([-ROBOT.l * (2 * np.sum(np.cos(th[:i]) * w[:i] ** 2)
                                 + np.cos(th[i]) * w[i] ** 2) for i in range(N)])
    ay_c = np.array([-ROBOT.l * (2 * np.sum(np.sin(th[:i]) * w[:i] ** 2)
                                 + np.sin(th[i]) * w[i] ** 2) for i in range(N)])
    vx, vy = Jx @ qd, Jy @ qd
    ax, ay, w_dot = Jx @ q_ddot + ax_c, Jy @ q_ddot + ay_c, Jt @ q_ddot
    T_dot = ROBOT.m * np.sum(vx * ax + vy * ay) + ROBOT.J * np.sum(w * w_dot)
    scale = np.abs(tau * qd[3:]).sum()
    assert abs(tau @ qd[3:] - T_dot) < 1e-11 * scale
    a_scale = np.abs(ax).sum() + np.abs(ay).sum()
    assert abs(ax.sum()) < 1e-12 * a_scale and abs(ay.sum()) < 1e-12 * a_scale
    L_dot = ROBOT.m * np.sum(x * ay - y * ax) + ROBOT.J * w_dot.sum()
    assert abs(L_dot) < 1e-12 * a_scale


def test_base_velocity_at_rest_zeroes_both_momenta():
    q, qd = state(10)
    w = base_velocity_at_rest(q, qd[3:], ROBOT)
    q_dot = np.concatenate((w, qd[3:]))
    Jx, Jy, Jt = jacobians(q, ROBOT.l)
    x, y, _ = centres(q, ROBOT.l)
    vx, vy = Jx @ q_dot, Jy @ q_dot
    assert abs(vx.sum()) < 1e-13 and abs(vy.sum()) < 1e-13
    L_ang = ROBOT.m * np.sum(x * vy - y * vx) + ROBOT.J * np.sum(Jt @ q_dot)
    assert abs(L_ang) < 1e-13


def test_dynamics_rejects_bad_law_and_slip_speed_and_caches_per_law():
    with pytest.raises(ValueError, match="unknown friction law 2"):
        Dynamics(ROBOT, 2, 1.0)
    with pytest.raises(ValueError, match="epsilon 0.0"):
        Dynamics(ROBOT, COULOMB, 0.0)
    with pytest.raises(ValueError, match="epsilon"):
        Dynamics(ROBOT, VISCOUS, float("nan"))
    a = dynamics_of(ROBOT, "coulomb", 0.25)
    assert a is dynamics_of(ROBOT, "coulomb", 0.25)
    assert dynamics_of(ROBOT, "coulomb", 0.5) is not a
    v = dynamics_of(ROBOT, "viscous", 0.25)
    assert v is not a and v is dynamics_of(ROBOT, "viscous", 0.5)  # eps ignored
    assert dynamics_of(Robot(n=N, m=0.3, l=0.05), "viscous") is not v
    assert dynamics_of(Robot(n=N, m=0.2, l=0.04), "viscous") is not v
    assert dynamics_of(Robot(n=N + 1, m=0.3, l=0.04), "viscous") is not v
    assert dynamics_of(ROBOT) is v  # viscous is the default
    assert dyn_mod.COMPILED in (True, False)
    # made directly, Coulomb's slip speed defaults to 1 m/s
    q, qd = state(14)
    c = coeffs(14)
    H, W, C = np.zeros((N + 2, N + 2)), np.zeros(N + 2), np.zeros(N + 2)
    Dynamics(ROBOT, COULOMB).terms(q, qd, *c, H, W, C)
    np.testing.assert_allclose(C, friction_force(q, qd, *c, ROBOT, "coulomb", 1.0), rtol=1e-11,
                               atol=1e-14)


def test_as_buffer_makes_contiguous_writeable_doubles():
    a = np.arange(6, dtype=np.int32)[::2]
    b = as_buffer(a)
    assert b.dtype == np.float64 and b.flags.c_contiguous and b.flags.writeable
    np.testing.assert_array_equal(b, [0.0, 2.0, 4.0])
    r = np.ones(3)
    r.setflags(write=False)
    c = as_buffer(r)
    assert c.flags.writeable and c is not r
    w = np.ones(3)
    assert as_buffer(w) is w  # already a buffer: no copy
    assert as_buffer([1, 2], dtype=np.uint8).dtype == np.uint8


# ------------------------------------------------------------------------------- friction

def test_friction_coefficients_by_hand():
    p = np.array([1.0, 2.0])
    l = 0.1
    cx, cy, ct = viscous_coefficients(p, 0.3, 0.6, l)
    np.testing.assert_allclose(cx, [0.3, 0.6], rtol=1e-15)
    np.testing.assert_allclose(cy, [0.6, 1.2], rtol=1e-15)
    np.testing.assert_allclose(ct, [0.01 * 0.3 / 3, 0.02 * 0.3 / 3], rtol=1e-14)
    mx, my, mt = coulomb_coefficients(p, 0.3, 0.6, l)
    np.testing.assert_allclose(mx, [0.3, 0.6], rtol=1e-15)
    np.testing.assert_allclose(my, [0.6, 1.2], rtol=1e-15)
    np.testing.assert_allclose(mt, [0.1 * 0.3 / 2, 0.2 * 0.3 / 2], rtol=1e-14)
    for law, want in (("viscous", (cx, cy, ct)), ("coulomb", (mx, my, mt))):
        for got, w in zip(coefficients(law, p, 0.3, 0.6, l), want, strict=True):
            np.testing.assert_allclose(got, w, rtol=1e-15)
        f = Friction(law, 0.3, 0.6, 1e-3)
        for got, w in zip(f.coefficients(p, l), want, strict=True):
            np.testing.assert_allclose(got, w, rtol=1e-15)


def test_friction_environment_object():
    f = Friction()
    assert (f.law, f.c_xo, f.c_yo, f.epsilon) == ("viscous", 0.1, 0.5, SLIP_SPEED)
    assert not f.coulomb and f.kernel_law() == (VISCOUS, 1.0)
    g = Friction("coulomb", 0.2, 0.7, 1e-3)
    assert g.coulomb and g.kernel_law() == (COULOMB, 1e-3)
    assert g.as_dict() == {"friction": "coulomb", "c_xo": 0.2, "c_yo": 0.7, "slip_speed": 1e-3}
    with pytest.raises(ValueError, match="friction must be one of viscous, coulomb; got 'x'"):
        Friction("x")
    with pytest.raises(ValueError, match="slip_speed"):
        Friction("coulomb", epsilon=2.0)


def test_law_and_slip_speed_checks():
    assert check_law("coulomb") == "coulomb" and check_law("viscous") == "viscous"
    with pytest.raises(ValueError, match=r"^friction must be one of viscous, coulomb; got 'dry'$"):
        check_law("dry")
    lo, hi = SLIP_SPEED_RANGE
    assert check_slip_speed(lo) == lo and check_slip_speed(hi) == hi
    assert check_slip_speed(1) == 1.0 and type(check_slip_speed(1)) is float
    assert (lo, hi) == (1e-8, 1.0)  # the table's range (the converged setting is at its floor)
    for bad in (lo * 0.99, hi * 1.01, float("nan"), float("inf"), "0.1", None, True):
        with pytest.raises(ValueError, match=r"^slip_speed must be in \[1e-08, 1\] m/s; got "):
            check_slip_speed(bad)


def test_friction_rate_by_hand():
    c_x, c_y = np.array([0.2, 0.4]), np.array([1.0, 3.0])
    assert friction_rate("viscous", c_x, c_y, 2.0) == 1.5
    assert friction_rate("coulomb", c_x, c_y, 2.0, 1e-2) == pytest.approx(3.0 / 0.02)
    # rotation binds: 1.5 max c_x > max c_y
    assert friction_rate("coulomb", np.array([4.0, 1.0]), c_y, 2.0, 0.5) == pytest.approx(6.0)
    assert friction_rate("coulomb", c_x, c_y, 1.0) == pytest.approx(3.0 / SLIP_SPEED)


def test_stable_step_and_contact_rows():
    p = np.array([1.0, 2.0, 3.0, 4.0, 5.0])
    c = Contact.from_normal_forces(p, 0.1, 0.5, 0.04)
    assert c.law == "viscous" and c.epsilon == SLIP_SPEED
    np.testing.assert_allclose(c.c_y, 0.5 * p)
    assert max_stable_step(c, 0.5) == STABILITY / (2.5 / 0.5)
    assert STABILITY == 2.0
    zero = Contact(p, np.zeros(N), np.zeros(N), np.zeros(N))
    assert max_stable_step(zero, 0.5) == np.inf
    k = Contact.of(p, Friction("coulomb", 0.1, 0.5, 1e-3), 0.04)
    assert (k.law, k.epsilon) == ("coulomb", 1e-3)
    np.testing.assert_allclose(k.c_theta, p * 0.04 * 0.1 / 2)
    assert max_stable_step(k, 0.5) == pytest.approx(2.0 / (2.5 / (1e-3 * 0.5)))
    rows = c.rows(3)
    assert all(r.shape == (3, N) and r.flags.writeable for r in rows)
    np.testing.assert_allclose(rows[0], np.tile(0.1 * p, (3, 1)))
    stack = Contact(p, np.ones((2, N)), 2 * np.ones((2, N)), 3 * np.ones((2, N)))
    r2 = stack.rows(2)
    np.testing.assert_allclose([r[:, 0] for r in r2], [[1, 1], [2, 2], [3, 3]])
    one = Contact(p, np.ones((1, N)), np.ones((1, N)), np.ones((1, N)))
    assert all(r.shape == (4, N) for r in one.rows(4))
    # as many states as links: a 1-D row and a (1, n) row are still spread over the stack
    assert all(r.shape == (N, N) for r in c.rows(N)) and all(
        r.shape == (N, N) for r in one.rows(N))
    np.testing.assert_allclose(c.rows(N)[1], np.tile(0.5 * p, (N, 1)))
    # the normal forces are kept with the coefficients they made
    assert c.p is p and k.p is p
    # a slow friction rate (below 1/s) still bounds the step
    slow = Contact.from_normal_forces(np.full(N, 0.01), 0.1, 0.5, 0.04)
    assert max_stable_step(slow, 1.0) == pytest.approx(2.0 / 0.005)


# ----------------------------------------------------------------------------- kinematics

def test_kinematic_matrices_by_hand():
    np.testing.assert_array_equal(K_matrix(3), [[1, 0, 0], [2, 1, 0], [2, 2, 1]])
    np.testing.assert_array_equal(J_phi_theta(3), [[1, 0, 0], [1, 1, 0], [1, 1, 1]])
    J = J_q_qbar(3)
    assert J.shape == (5, 5)
    np.testing.assert_array_equal(J[:2], [[1, 0, 0, 0, 0], [0, 1, 0, 0, 0]])
    np.testing.assert_array_equal(J[2:], [[0, 0, 1, 0, 0], [0, 0, 1, 1, 0], [0, 0, 1, 1, 1]])
    np.testing.assert_allclose(K_mean(3), [5 / 3, 1.0, 1 / 3])
    for a in (K_matrix(3), J_phi_theta(3), J_q_qbar(3), K_mean(3)):  # cached: read-only
        assert not a.flags.writeable


def test_link_angles_positions_and_centre_of_mass_against_the_loop():
    q, qd = state(11)
    x, y, th = centres(q, ROBOT.l)
    np.testing.assert_allclose(link_angles(q[2], q[3:]), th, rtol=1e-15, atol=1e-15)
    batch = link_angles(np.array([q[2], 0.0]), np.stack((q[3:], np.ones(N - 1))))
    np.testing.assert_allclose(batch, [th, np.arange(N)], rtol=1e-15, atol=1e-15)
    np.testing.assert_allclose(link_rates(qd[2], qd[3:]), jacobians(q, ROBOT.l)[2] @ qd,
                               rtol=1e-14, atol=1e-14)
    px, py = link_positions(q[0], q[1], th, ROBOT.l)
    np.testing.assert_allclose(px, x, rtol=1e-14)
    np.testing.assert_allclose(py, y, rtol=1e-14)
    jx, jy = joint_positions(q[0], q[1], th, ROBOT.l)
    assert jx.size == N + 1
    np.testing.assert_allclose((jx[:-1] + jx[1:]) / 2, x, rtol=1e-14)  # centres: midpoints
    np.testing.assert_allclose((jy[:-1] + jy[1:]) / 2, y, rtol=1e-14)
    assert (jx[0], jy[0]) == (q[0], q[1])
    np.testing.assert_allclose(center_of_mass(q[0], q[1], th, ROBOT.l), [x.mean(), y.mean()],
                               rtol=1e-14)
    Jx, Jy, Jt = jacobians(q, ROBOT.l)
    np.testing.assert_allclose(
        center_of_mass_velocity(qd[0], qd[1], th, Jt @ qd, ROBOT.l),
        [(Jx @ qd).mean(), (Jy @ qd).mean()], rtol=1e-13)


def test_link_jacobians_are_the_derivatives_of_the_centres():
    """In the link coordinates qbar = [x_h, y_h, theta]: columns by complex step of the
    centres written in theta; a batch of two angle sets."""
    rng = np.random.default_rng(12)
    thetas = rng.uniform(-2, 2, (2, N))
    l = 0.07
    Jx, Jy = link_jacobians(thetas, l)
    assert Jx.shape == (2, N, N + 2)
    for b in range(2):
        th = thetas[b]
        q = np.concatenate(([0.3, -0.1, th[0]], np.diff(th)))
        jx, jy, _ = jacobians(q, l)
        Jqq = np.eye(N + 2)
        Jqq[2:, 2:] = np.tril(np.ones((N, N)))
        np.testing.assert_allclose(Jx[b], jx @ np.linalg.inv(Jqq), rtol=1e-12, atol=1e-14)
        np.testing.assert_allclose(Jy[b], jy @ np.linalg.inv(Jqq), rtol=1e-12, atol=1e-14)


# ----------------------------------------------------------------------- robot and presets

def test_robot_parameters_and_checks():
    r = Robot(n=4, m=0.6, l=0.05, g=10.0)
    assert r.J == pytest.approx(0.6 * 0.1**2 / 12)
    assert r.total_mass == pytest.approx(2.4) and r.weight == pytest.approx(24.0)
    assert Robot(n=64).n == 64
    d = Robot()
    assert (d.n, d.m, d.l, d.g) == (16, 5.0 / 16.0, 1.0 / 32.0, 9.81)
    for bad in ({"n": 3}, {"n": 65}, {"n": 5.0}, {"n": True and 4.5}):
        with pytest.raises(ValueError, match=r"^links must be an integer in \[4, 64\]; got "):
            Robot(**bad)
    for name in ("m", "l", "g"):
        for value in (0.0, -1.0, float("nan")):
            with pytest.raises(ValueError, match=rf"^{name} must be > 0; got "):
                Robot(**{name: value})


def test_environments_by_name():
    assert environment("a") == (0.01, 0.03) and environment("h") == (0.1, 1.0)
    assert environment("f") == ENVIRONMENTS["f"] == (0.1, 0.5)
    with pytest.raises(ValueError, match=r"^env must be one of a, b, c, d, e, f, g, h; got 'z'$"
                       ) as info:
        environment("z")
    assert info.value.__cause__ is None and info.value.__suppress_context__
