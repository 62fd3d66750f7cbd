"""The friction seam (snake_model.physics.friction) against independent truths: hand-worked
Coulomb forces, the power balance of whole runs under both laws, the convergence in the slip
speed epsilon, and the viscous law left as it was."""

import math

import numpy as np
import pytest
from snake_model.engine.case import Case
from snake_model.engine.simulation import simulate
from snake_model.physics.dynamics import equations_of_motion, friction_bar
from snake_model.physics.friction import (
    SLIP_SPEED,
    Friction,
    check_law,
    coulomb_coefficients,
    friction_rate,
    viscous_coefficients,
)
from snake_model.physics.robot import Robot
from snake_model.physics.tracking import Contact, max_stable_step

L = 1.0 / 32.0
MU_X, MU_Y = 0.1, 0.5


def _coulomb_c(theta, qbar_dot, p, eps=1e-6):
    c_x, c_y, c_th = coulomb_coefficients(np.asarray(p, float), MU_X, MU_Y, L)
    return friction_bar(np.asarray(theta, float), L, c_x, c_y, c_th, np.asarray(qbar_dot, float),
                        "coulomb", eps)


# --------------------------------------------------------------- hand-worked Coulomb forces

@pytest.mark.parametrize("angle", [0.0, 0.3, -2.0])
@pytest.mark.parametrize("speed", [1e-3, 0.05, 2.0])
def test_sliding_along_the_link_costs_mu_x_p_against_the_slip(angle, speed):
    """A straight body at heading ``angle`` sliding along itself: every link is pushed back
    along the body by mu_x p_i, whatever the speed (outside the band)."""
    n = 4
    p = np.array([1.0, 2.0, 0.5, 3.0])
    theta = np.full(n, angle)
    v = speed * np.array([math.cos(angle), math.sin(angle)])
    cbar = _coulomb_c(theta, np.concatenate((v, np.zeros(n))), p)
    force = -cbar[:2]  # C is on the left of eq 32: the force on the body is -C
    want = -MU_X * p.sum() * v / speed
    np.testing.assert_allclose(force, want, rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(cbar[2:], 0.0, atol=1e-15)  # no torque: slip along the axis


@pytest.mark.parametrize("angle", [0.0, 1.1])
def test_sliding_across_the_link_costs_mu_y_p(angle):
    n = 4
    p = np.array([2.0, 1.0, 1.5, 0.5])
    theta = np.full(n, angle)
    normal = np.array([-math.sin(angle), math.cos(angle)])
    v = -0.2 * normal
    cbar = _coulomb_c(theta, np.concatenate((v, np.zeros(n))), p)
    np.testing.assert_allclose(-cbar[:2], MU_Y * p.sum() * normal, rtol=1e-12)


def test_oblique_slip_is_opposed_componentwise_and_dissipates():
    """A link at 0.4 rad slipping at 0.1 m/s in x: v_par = 0.1 cos 0.4 > 0 and v_perp =
    -0.1 sin 0.4 < 0, so the force is -mu_x p e_par + mu_y p e_perp (worked by hand), and
    its power -F.v is positive."""
    a, p = 0.4, np.array([3.0, 0.0, 0.0, 0.0])  # only the head link carries weight
    e_par, e_perp = np.array([math.cos(a), math.sin(a)]), np.array([-math.sin(a), math.cos(a)])
    v = np.array([0.1, 0.0])
    cbar = _coulomb_c(np.full(4, a), np.concatenate((v, np.zeros(4))), p)
    want = -MU_X * 3.0 * e_par + MU_Y * 3.0 * e_perp
    np.testing.assert_allclose(-cbar[:2], want, rtol=1e-12)
    assert float(cbar[:2] @ v) > 0.0


def test_rotation_costs_mu_y_p_at_the_centre_and_l_mu_x_p_over_2_about_it():
    """The tail link turning alone at w (its centre moves l w across it, eq 9): the force
    across is mu_y p and the torque about the centre mu_theta p = (l mu_x / 2) p (eq C2), so
    the generalised force on theta_n is l mu_y p + l mu_x p / 2; the other links carry no
    weight."""
    n, w, p3 = 4, 10.0, 2.0
    p = np.array([0.0, 0.0, 0.0, p3])
    qbar_dot = np.zeros(n + 2)
    qbar_dot[2 + n - 1] = w
    cbar = _coulomb_c(np.zeros(n), qbar_dot, p)
    assert cbar[2 + n - 1] == pytest.approx(L * MU_Y * p3 + L * MU_X * p3 / 2.0, rel=1e-12)


def test_the_band_is_viscous_with_slope_mu_p_over_epsilon():
    """Inside the band, tanh(v/eps) ~ v/eps: a slip of eps/1000 meets mu p v / eps."""
    eps, p = 1e-3, np.array([2.0, 2.0, 1.0, 1.0])
    v = eps * 1e-3
    cbar = _coulomb_c(np.zeros(4), [v, 0.0, 0.0, 0.0, 0.0, 0.0], p, eps)
    assert cbar[0] == pytest.approx(MU_X * p.sum() * v / eps, rel=1e-6)


def test_the_rotational_coefficient_is_the_integral_over_the_link():
    """mu_theta = l mu_x / 2: Coulomb force density mu_x p / (2l) at every point of a link in
    pure rotation, integrated as torque over [-l, l] (the paper's derivation of c_theta with
    the viscous density replaced), by quadrature."""
    s = np.linspace(-L, L, 200_001)
    torque = np.trapezoid(np.abs(s) * MU_X * 1.0 / (2 * L), s)
    assert coulomb_coefficients(np.array([1.0]), MU_X, MU_Y, L)[2][0] == pytest.approx(
        torque, rel=1e-8)
    # and the paper's: viscous density c_xo p s w / (2l) -> p l^2 c_xo / 3
    assert viscous_coefficients(np.array([1.0]), MU_X, MU_Y, L)[2][0] == pytest.approx(
        np.trapezoid(s**2 * MU_X / (2 * L), s), rel=1e-8)


# ------------------------------------------------------------------------ step bound

def test_step_bound_follows_the_regularised_stiffness():
    """The step bound is STABILITY over mu p / (eps m) (the tanh slope at zero) under Coulomb,
    over c_y / m under viscous friction (as before)."""
    robot = Robot()
    p = np.full(robot.n, robot.m * robot.g)
    visc = Contact.from_normal_forces(p, 0.1, 0.5, robot.l)
    assert max_stable_step(visc, robot.m) == 2.0 / (float(np.max(visc.c_y)) / robot.m)
    for eps in (1e-3, 1e-5):
        coul = Contact.of(p, Friction("coulomb", 0.1, 0.5, eps), robot.l)
        assert max_stable_step(coul, robot.m) == pytest.approx(
            2.0 * eps * robot.m / (0.5 * robot.m * robot.g), rel=1e-12)
    # rotation binds when mu_x is large: 1.5 mu_x p / (eps m)
    rate = friction_rate("coulomb", np.array([1.0]), np.array([0.2]), 1.0, 1e-3)
    assert rate == pytest.approx(1.5e3)


def test_bad_law_names_the_parameter_and_the_laws():
    with pytest.raises(ValueError, match="friction must be one of viscous, coulomb; got 'dry'"):
        check_law("dry")
    with pytest.raises(ValueError, match="friction must be one of"):
        Case("lateral_undulation", 0.5, 5.0, 0.1, 0.5, friction="Coulomb")
    with pytest.raises(ValueError, match="slip_speed must be in"):
        Case("lateral_undulation", 0.5, 5.0, 0.1, 0.5, friction="coulomb", slip_speed=0.0)


# --------------------------------------------------------------------- power balance

def _independent_dissipation(q, q_dot, p, law, c_xo, c_yo, eps):
    """sum_i (-F_i . v_i - T_i w_i): link velocities from eq 9 written out here, the laws
    written out here (sec V and eqs C1-C2)."""
    n = p.size
    theta = q[2] + np.concatenate(([0.0], np.cumsum(q[3:])))
    w = q_dot[2] + np.concatenate(([0.0], np.cumsum(q_dot[3:])))
    s, c = np.sin(theta), np.cos(theta)
    vx, vy = np.empty(n), np.empty(n)
    for i in range(n):  # centre of link i: head + l (2 sum_{j<i} e_j + e_i)
        vx[i] = q_dot[0] - L * (2 * np.sum(s[:i] * w[:i]) + s[i] * w[i])
        vy[i] = q_dot[1] + L * (2 * np.sum(c[:i] * w[:i]) + c[i] * w[i])
    v_par, v_perp = c * vx + s * vy, c * vy - s * vx
    if law == "viscous":
        f_par, f_perp, t = c_xo * p * v_par, c_yo * p * v_perp, p * L**2 * c_xo / 3 * w
    else:
        f_par = c_xo * p * np.tanh(v_par / eps)
        f_perp = c_yo * p * np.tanh(v_perp / eps)
        t = p * L * c_xo / 2 * np.tanh(L * w / eps)
    return float(np.sum(f_par * v_par + f_perp * v_perp + t * w))


@pytest.mark.parametrize("law,eps", [("viscous", SLIP_SPEED), ("coulomb", 1e-3)])
def test_power_balance_over_a_whole_run(law, eps):
    """Work of the yaw torques = friction dissipation + change of kinetic energy, over a whole
    run (lateral undulation: every link grounded, p = m g throughout), each side integrated
    from the recorded states by the trapezoid rule, the dissipation and the kinetic energy
    computed independently of the engine's friction."""
    case = Case("lateral_undulation", 0.8, 5.0, 0.1, 0.5, periods=1.0, steps_per_period=2048,
                friction=law, slip_speed=eps, integrator="rk4")
    res = simulate(case, record=True)
    s = res.series
    t, q, qd, tau, p = s["t"], s["q"], s["q_dot"], s["tau"], s["p"]
    n = case.links
    yaw = np.einsum("ij,ij->i", tau, qd[:, 3:])  # signed tau . phi_dot
    diss = np.array([_independent_dissipation(q[i], qd[i], p[i], law, case.c_xo, case.c_yo,
                                              eps) for i in range(t.size)])
    robot = case.robot
    ke = [0.5 * qd[i] @ equations_of_motion(q[i], qd[i], np.zeros(n), np.zeros(n),
                                            np.zeros(n), robot)[0] @ qd[i] for i in (0, -1)]
    work, lost = np.trapezoid(yaw, t), np.trapezoid(diss, t)
    residual = work - lost - (ke[1] - ke[0])
    assert lost > 0.0
    assert abs(residual) < 1e-5 * lost, (work, lost, ke, residual / lost)


# -------------------------------------------------------------------- epsilon convergence

def test_coulomb_figures_converge_as_the_slip_speed_shrinks():
    """Speed and E_yaw at epsilon = 1e-3, 3e-4, 1e-4 (sidewinding, f, half a period): each
    threefold cut of epsilon shrinks the change, and the default (1e-4) lies within 1e-3 of
    the value at epsilon / 3 in speed."""
    figs = []
    for eps in (1e-3, 3e-4, 1e-4, 3.3e-5):
        r = simulate(Case("sidewinding", 0.9, 5.0, 0.1, 0.5, periods=0.5, friction="coulomb",
                          slip_speed=eps, integrator="rk4"))
        figs.append((r.speed, r.E_yaw))
    figs = np.array(figs)
    d = np.abs(np.diff(figs, axis=0))
    assert np.all(d[1:] < d[:-1]), figs
    assert abs(figs[2, 0] - figs[3, 0]) < 1e-3 * figs[3, 0], figs


# -------------------------------------------------------------------------- viscous kept

def test_viscous_is_the_default_and_the_same_figures():
    a = simulate(Case("sidewinding", 0.7, 3.0, 0.1, 0.5, periods=0.5))
    b = simulate(Case("sidewinding", 0.7, 3.0, 0.1, 0.5, periods=0.5, friction="viscous",
                      slip_speed=1e-2))
    assert a.summary() == {**b.summary(), "slip_speed": a.case.slip_speed}
    assert a.case.friction == "viscous"
