"""Offline simulation against laws that must hold: conservation without friction, zero pitch
energy for lateral undulation, E_pitch * omega depending on the shape only, and convergence."""

import numpy as np
import pytest
from snake_model.engine.simulation import Case, initial_state, simulate
from snake_model.physics.kinematics import J_q_qbar, link_angles, link_jacobians, link_positions

CHECK = dict(gait="sidewinding", alpha=1.0, omega=5.0, c_xo=0.1, c_yo=0.5)


def momenta(q: np.ndarray, q_dot: np.ndarray, robot) -> tuple[np.ndarray, float]:
    """Total linear momentum and angular momentum about the CM, from the link velocities."""
    theta = link_angles(q[2], q[3:])
    J_x, J_y = link_jacobians(theta, robot.l)
    qbar_dot = J_q_qbar(robot.n) @ q_dot
    xd, yd = J_x @ qbar_dot, J_y @ qbar_dot
    x, y = link_positions(q[0], q[1], theta, robot.l)
    P = robot.m * np.array([xd.sum(), yd.sum()])
    L = robot.m * np.sum((x - x.mean()) * yd - (y - y.mean()) * xd) + robot.J * qbar_dot[2:].sum()
    return P, L


@pytest.mark.parametrize("gait", ["lateral_undulation", "sidewinding", "sinus_lifting"])
def test_momentum_conserved_without_friction(gait):
    case = Case(gait, 0.9, 3.0, 0.0, 0.0, periods=1.0, steps_per_period=1024)
    y0 = initial_state(case)
    n2 = case.links + 2
    y0[n2:n2 + 3] += [0.02, -0.01, 0.3]  # give the base a push: non-zero momenta to conserve
    res = simulate(case, record=True, y0=y0)
    P0, L0 = momenta(res.series["q"][0], res.series["q_dot"][0], case.robot)
    assert np.linalg.norm(P0) > 1e-3 and abs(L0) > 1e-4
    for q, q_dot in zip(res.series["q"], res.series["q_dot"], strict=True):
        P, L = momenta(q, q_dot, case.robot)
        assert np.linalg.norm(P - P0) < 1e-8 * np.linalg.norm(P0)
        assert abs(L - L0) < 1e-8 * abs(L0)


def test_lateral_undulation_has_no_pitch_energy():
    res = simulate(Case("lateral_undulation", 0.5, 0.5, 0.1, 0.3))
    assert res.E_pitch == 0.0 and res.E_yaw > 0.0
    assert res.speed > 0.0


@pytest.mark.parametrize("gait", ["sidewinding", "sinus_lifting"])
def test_pitch_energy_times_omega_depends_on_shape_only(gait):
    a = simulate(Case(gait, 0.8, 2.0, 0.1, 0.5))
    b = simulate(Case(gait, 0.8, 7.0, 0.01, 0.1))  # other speed, other friction: same shapes
    assert a.E_pitch > 0.0
    assert a.E_pitch * 2.0 == pytest.approx(b.E_pitch * 7.0, rel=1e-6)


@pytest.mark.parametrize("kwargs", [CHECK,
                                    dict(gait="lateral_undulation", alpha=0.5, omega=0.5,
                                         c_xo=0.1, c_yo=0.3),
                                    dict(gait="sinus_lifting", alpha=1.0, omega=5.0,
                                         c_xo=0.1, c_yo=0.5)])
def test_converged_to_1e4(kwargs):
    """Tightening the step tenfold changes speed and efficiency by less than 1e-4 relative."""
    case = Case(**kwargs)
    base = simulate(case)
    fine = simulate(Case(**kwargs, steps_per_period=10 * case.steps_per_period))
    assert fine.speed == pytest.approx(base.speed, rel=1e-4)
    assert fine.efficiency == pytest.approx(base.efficiency, rel=1e-4)


def test_check_case_moves_and_costs_energy():
    s = simulate(Case(**CHECK)).summary()
    assert s["status"] == "ok" and s["infeasible_steps"] == 0
    # it moves (more than 0.1 m, a tenth of its 1 m body, in 2.1 periods)
    cm0, cm1 = np.array(s["cm_start"]), np.array(s["cm_end"])
    assert np.linalg.norm(cm1 - cm0) > 0.1 and s["distance"] == pytest.approx(
        np.linalg.norm(cm1 - cm0), rel=1e-12)
    # and it costs energy: every joint draws a positive amount, yaw and pitch
    res = simulate(Case(**CHECK))
    assert np.all(res.e_yaw > 0) and np.all(res.e_pitch > 0)
    assert s["E_yaw_work"] > 0 and s["E_yaw_heat"] > 0 and s["E_pitch_heat"] > 0
    assert s["E_total"] == pytest.approx(s["E_yaw"] + s["E_pitch"], rel=1e-12)
    assert s["t_end"] == pytest.approx(2.1 * 2 * np.pi / 5.0)
    assert s["speed"] == pytest.approx(s["distance"] / s["t_end"])
    assert s["efficiency"] == pytest.approx(s["distance"] / s["E_total"])


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [(dict(alpha=2.0), r"alpha must be in \(0, 2\)"), (dict(alpha=0.0), "alpha"),
     (dict(omega=-1.0), "omega must be > 0"), (dict(c_xo=-0.1), "c_xo"),
     (dict(gait="crawl"), "gait must be one of"), (dict(links=3), "links"),
     (dict(end_links="x"), "end_links")],
)
def test_bad_case_is_refused(kwargs, message):
    with pytest.raises(ValueError, match=message):
        Case(**{**CHECK, **kwargs})


def test_batch_equals_single_runs():
    """Environments integrated as one batch give what each gives alone (within 1e-4 where the
    batch takes a smaller step for its stiffest member, to rounding elsewhere)."""
    from snake_model.engine.simulation import simulate_batch
    from snake_model.physics.environments import ENVIRONMENTS
    for gait, omega in (("sinus_lifting", 0.3), ("sidewinding", 9.0)):
        cases = [Case(gait, 0.7, omega, *env, periods=1.0) for env in ENVIRONMENTS.values()]
        for batch, single in zip(simulate_batch(cases), map(simulate, cases), strict=True):
            assert batch.speed == pytest.approx(single.speed, rel=1e-4)
            assert batch.efficiency == pytest.approx(single.efficiency, rel=1e-4)
            assert batch.E_pitch == pytest.approx(single.E_pitch, rel=1e-6)


def test_batch_refuses_cases_that_differ_in_more_than_friction():
    from snake_model.engine.simulation import simulate_batch
    base = Case("sidewinding", 0.7, 5.0, 0.1, 0.5, periods=0.2)
    simulate_batch([base, Case("sidewinding", 0.7, 5.0, 0.01, 0.03, periods=0.2)])  # friction
    for other in (Case("sidewinding", 0.7, 5.0, 0.1, 0.5, periods=0.3),
                  Case("sidewinding", 0.7, 5.0, 0.1, 0.5, periods=0.2, end_links="zero"),
                  Case("sinus_lifting", 0.7, 5.0, 0.1, 0.5, periods=0.2)):
        with pytest.raises(ValueError, match="differ in c_xo, c_yo only"):
            simulate_batch([base, other])


@pytest.mark.parametrize("gait", ["sidewinding", "sinus_lifting", "lateral_undulation"])
def test_power_balance_and_weight_at_every_step(gait):
    """Along a run: sum(p) = n m g, and the yaw power sum(tau phi_dot) equals the friction
    dissipation plus dT/dt, with dT/dt from the link accelerations worked out by hand."""
    from snake_model.gait.serpenoid import serpenoid
    from snake_model.physics.dynamics import computed_torque, equations_of_motion
    from snake_model.physics.environments import viscous_coefficients
    case = Case(gait, 0.9, 4.0, 0.1, 0.5, periods=1.0)
    res = simulate(case, record=True)
    r, s = case.robot, res.series
    n, l = r.n, r.l
    K = 2.0 * np.tril(np.ones((n, n)), -1) + np.eye(n)
    for t, q, q_dot, tau, p in zip(s["t"], s["q"], s["q_dot"], s["tau"], s["p"], strict=True):
        assert p.sum() == pytest.approx(r.weight, rel=1e-12)
        c_x, c_y, c_th = viscous_coefficients(p, case.c_xo, case.c_yo, l)
        _, _, u = serpenoid(case.omega * t, case.omega, case.alpha, case.T, n)
        H, W_vec, C_vec = equations_of_motion(q, q_dot, c_x, c_y, c_th, r)
        tau_now, w_ddot = computed_torque(H, W_vec, C_vec, u)
        assert np.allclose(tau_now, tau, atol=1e-12)
        theta = link_angles(q[2], q[3:])
        th_d = link_angles(q_dot[2], q_dot[3:])
        th_dd = link_angles(w_ddot[2], u)
        c, sn = np.cos(theta), np.sin(theta)
        xd = q_dot[0] - l * K @ (sn * th_d)
        yd = q_dot[1] + l * K @ (c * th_d)
        xdd = w_ddot[0] - l * K @ (c * th_d**2 + sn * th_dd)
        ydd = w_ddot[1] + l * K @ (-sn * th_d**2 + c * th_dd)
        dT = r.m * (xd @ xdd + yd @ ydd) + r.J * th_d @ th_dd
        v_par, v_perp = c * xd + sn * yd, -sn * xd + c * yd
        dissipation = np.sum(c_x * v_par**2 + c_y * v_perp**2 + c_th * th_d**2)
        power = tau @ q_dot[3:]
        assert abs(power - dissipation - dT) < 1e-6 * (abs(power) + abs(dT) + dissipation)


@pytest.mark.parametrize("gait", ["sidewinding", "lateral_undulation"])
def test_converged_where_friction_sets_the_step(gait, monkeypatch):
    """At low omega the step is capped by the fastest friction mode: a tenfold tighter cap
    changes speed and efficiency by less than 1e-4 relative."""
    import snake_model.physics.tracking as tracking

    case = Case(gait, 1.0, 0.3, 0.1, 1.0, periods=0.5)
    base = simulate(case)
    monkeypatch.setattr(tracking, "STABILITY", tracking.STABILITY / 10)
    fine = simulate(case)
    assert fine.steps > 5 * base.steps  # the cap did bind
    assert fine.speed == pytest.approx(base.speed, rel=1e-4)
    assert fine.efficiency == pytest.approx(base.efficiency, rel=1e-4)
