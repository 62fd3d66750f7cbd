"""Physics and protocol of the check case's bag: grounding masks by the criteria, the weight on
the ground, the vertical equilibrium, and the energy bookkeeping (eq 41)."""

from __future__ import annotations

import numpy as np
import pytest
from _graph_tools import CHECK, expected_mask, needs_graph

pytestmark = [needs_graph, pytest.mark.ros, pytest.mark.integration]

N = 16


def _robot():
    from snake_model.physics.robot import Robot
    return Robot(n=N)


def _by_step(msgs: list) -> dict:
    out = {}
    for m in msgs:
        assert int(m.step) not in out, f'step {m.step} twice'
        out[int(m.step)] = m
    return out


@pytest.mark.timeout(400)
def test_targets_follow_the_serpenoid(check_run) -> None:
    from snake_model.gait.serpenoid import serpenoid
    for yt in check_run['msgs']['/gait/yaw_targets']:
        assert (yt.gait, yt.alpha, yt.omega, yt.t_shape) == (CHECK['gait'], 1.0, 5.0, 2.0)
        phi, phi_dot, phi_ddot = serpenoid(yt.phase, yt.omega, yt.alpha, yt.t_shape, N)
        np.testing.assert_allclose(yt.phi, phi, rtol=0, atol=1e-12)
        np.testing.assert_allclose(yt.phi_dot, phi_dot, rtol=0, atol=1e-11)
        np.testing.assert_allclose(yt.phi_ddot, phi_ddot, rtol=0, atol=1e-10)
        hold = serpenoid(yt.phase + 0.5 * yt.omega * yt.dt, 0.0, yt.alpha, yt.t_shape, N)[0]
        np.testing.assert_allclose(yt.phi_hold, hold, rtol=0, atol=1e-12)


@pytest.mark.timeout(400)
def test_grounding_masks_follow_the_criteria(check_run) -> None:
    msgs = check_run['msgs']
    yts = _by_step(msgs['/gait/yaw_targets'])
    masks = _by_step(msgs['/gait/yaw_targets'])
    assert sorted(masks) == sorted(yts)
    wrong = [k for k, yt in yts.items()
             if not np.array_equal(np.asarray(masks[k].grounded, bool), expected_mask(yt))]
    assert not wrong, f'masks differ from serpenoid_mask at steps {wrong[:10]}'
    lifted = [k for k in masks if not np.all(masks[k].grounded)]
    assert len(lifted) > len(masks) // 2, 'sidewinding should lift links at most steps'
    assert all(masks[k].gait == yts[k].gait for k in masks)


@pytest.mark.timeout(400)
def test_normal_forces_carry_the_weight(check_run) -> None:
    """p sums to n m g at every step, is 0 on lifted links, >= 0, and is the contact of the
    step's PitchTorques. The closing sample N (no step follows) carries the contact of the
    last integrated step N-1."""
    r = _robot()
    msgs = check_run['msgs']
    masks = _by_step(msgs['/gait/yaw_targets'])
    pts = _by_step(msgs['/torque/pitch_torques'])
    weight = r.n * r.m * r.g
    nfs = _by_step(msgs['/sim/normal_forces'])
    assert sorted(nfs) == sorted(masks)
    last = max(nfs)
    for k, nf in nfs.items():
        p = np.asarray(nf.p, float)
        grounded = np.asarray(nf.grounded, bool)
        assert p.shape == (N,) and grounded.shape == (N,)
        assert abs(p.sum() - weight) <= 1e-9 * weight, (k, p.sum(), weight)
        assert not nf.fallback, k
        assert np.all(p[~grounded] == 0.0), k
        assert p.min() >= -1e-9 * weight, (k, p.min())
        held = k if k < last else k - 1
        assert np.array_equal(grounded, np.asarray(masks[held].grounded, bool)), k
        np.testing.assert_allclose(p, pts[held].p, rtol=0, atol=1e-8 * weight, err_msg=str(k))
        assert (nf.c_xo, nf.c_yo) == (CHECK['c_xo'], CHECK['c_yo'])


@pytest.mark.timeout(400)
def test_pitch_torques_satisfy_the_equilibrium(check_run) -> None:
    from snake_model.physics.statics import equilibrium_residual
    from snake_msgs.msg import PitchTorques
    r = _robot()
    msgs = check_run['msgs']
    yts = _by_step(msgs['/gait/yaw_targets'])
    masks = _by_step(msgs['/gait/yaw_targets'])
    pts = _by_step(msgs['/torque/pitch_torques'])
    assert sorted(pts) == sorted(yts)
    worst = 0.0
    for k, pt in pts.items():
        assert pt.status == PitchTorques.STATUS_SOLVED, (k, pt.reason)
        phi, grounded = np.asarray(pt.phi, float), np.asarray(pt.grounded, bool)
        np.testing.assert_array_equal(phi, yts[k].phi_hold)
        np.testing.assert_array_equal(grounded, np.asarray(masks[k].grounded, bool))
        res = equilibrium_residual(phi, grounded, (pt.p, pt.tau_hat, pt.n_roll, pt.f),
                                   r.m, r.l, r.g)
        worst = max(worst, res)
        assert res < 1e-9, (k, res)
    lifting = [k for k, pt in pts.items() if np.max(np.abs(pt.tau_hat)) > 1e-3]
    assert lifting, 'no step needed pitch torque: the lifted links carry no weight?'
    assert worst < 1e-9


@pytest.mark.timeout(400)
def test_energy_never_decreases(check_run) -> None:
    es = sorted(check_run['msgs']['/energy/state'], key=lambda m: int(m.step))
    e_yaw = np.array([m.e_yaw for m in es])
    e_pitch = np.array([m.e_pitch for m in es])
    assert e_yaw.shape == e_pitch.shape == (len(es), N - 1)
    assert np.all(e_yaw[0] == 0) and np.all(e_pitch[0] == 0)
    assert np.all(np.diff(e_yaw, axis=0) >= 0), 'a yaw joint energy decreased'
    assert np.all(np.diff(e_pitch, axis=0) >= 0), 'a pitch joint energy decreased'
    for m, ey, ep in zip(es, e_yaw, e_pitch, strict=True):
        assert abs(m.e_yaw_total - ey.sum()) <= 1e-12 * max(1.0, m.e_yaw_total)
        assert abs(m.e_pitch_total - ep.sum()) <= 1e-12 * max(1.0, m.e_pitch_total)
        assert abs(m.e_total - m.e_yaw_total - m.e_pitch_total) <= 1e-12 * max(1.0, m.e_total)
    assert e_yaw[-1].min() > 0 and e_pitch[-1].sum() > 0


@pytest.mark.timeout(400)
def test_monitor_energy_matches_joint_states(check_run) -> None:
    """The monitor's running totals = eq 41 integrated over the recorded joint states."""
    from snake_bags.bag_analysis import read_run
    from snake_bags.run_figures import joint_state_energy
    s = check_run['summary']
    run = read_run(s['bag'])
    jy, jp = joint_state_energy(run)
    assert run.t.size == s['steps'] + 1
    np.testing.assert_array_equal(run.energy.t, run.t)
    np.testing.assert_allclose(run.energy.e_yaw_total, jy, rtol=1e-9, atol=1e-15)
    np.testing.assert_allclose(run.energy.e_pitch_total, jp, rtol=1e-9, atol=1e-15)
    assert abs(s['E_yaw'] / jy[-1] - 1) < 1e-9
    assert abs(s['E_pitch'] / jp[-1] - 1) < 1e-9
    assert abs(s['E_total'] / (jy[-1] + jp[-1]) - 1) < 1e-9
