"""Killing the torque node mid-run (SIGKILL): the simulator drops the lifted links (fallback: all
grounded, p = m g), reports it once (/sim/status WARN, one log line); a restarted torque node
brings the gait back (fallback false, masks with lifted links again)."""

from __future__ import annotations

import signal
import traceback
from pathlib import Path

import numpy as np
import pytest
from _graph_tools import (
    ManualGraph,
    Probe,
    endless_params,
    needs_graph,
    reserve_domain,
    wait_until,
)

pytestmark = [needs_graph, pytest.mark.ros, pytest.mark.integration]

N = 16
TORQUE_TIMEOUT = 0.2  # wall s the lockstep simulator waits for pitch torques
FALLBACK_WARN = 'pitch torques missing or invalid'


def _nf(probe: Probe) -> list:
    return probe.get('/sim/normal_forces')


@pytest.fixture(scope='module')
def outage(tmp_path_factory) -> dict:
    from diagnostic_msgs.msg import DiagnosticStatus
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
    from snake_msgs.msg import NormalForces, YawTargets

    run_dir = Path(tmp_path_factory.mktemp('outage')) / 'run'
    reliable = QoSProfile(depth=10000, reliability=ReliabilityPolicy.RELIABLE)
    latched = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL)
    commands = QoSProfile(depth=10000, reliability=ReliabilityPolicy.RELIABLE,
                          durability=DurabilityPolicy.TRANSIENT_LOCAL)
    out: dict = {}
    params = endless_params(run_dir, bag=False,
                            simulator={'torque_timeout': TORQUE_TIMEOUT})
    with reserve_domain() as d:
        graph = ManualGraph(run_dir, d, params)
        probe = Probe(d)
        out['graph'] = graph

        def alive_except(*names):
            dead = [n for n in graph.dead() if n not in names]
            if dead:
                raise RuntimeError(f'{dead} exited\n{graph.tails()}')

        try:
            probe.subscribe('/sim/normal_forces', NormalForces, reliable)
            # transient-local, as published: a probe matched late still gets every mask
            probe.subscribe('/gait/yaw_targets', YawTargets, commands)
            probe.subscribe('/sim/status', DiagnosticStatus, latched)
            graph.start_all()

            def progressed(k):
                alive_except()
                nfs = _nf(probe)
                return nfs and int(nfs[-1].step) >= k
            wait_until(lambda: progressed(40), 180.0, 'step 40')
            out['k_kill'] = int(_nf(probe)[-1].step)
            graph.signal('torque', signal.SIGKILL)
            graph.wait('torque', 30.0)

            def fallback_steps():
                alive_except('torque')
                return sum(bool(m.fallback) for m in _nf(probe)) >= 5
            wait_until(fallback_steps, 120.0, '5 fallback steps')
            wait_until(lambda: any(s.level == DiagnosticStatus.WARN
                                   for s in probe.get('/sim/status')), 30.0,
                       '/sim/status WARN')
            out['k_restart'] = int(_nf(probe)[-1].step)
            graph.start('torque')

            def recovered():
                alive_except()
                nfs = _nf(probe)
                last_fb = max(int(m.step) for m in nfs if m.fallback)
                good = [m for m in nfs if int(m.step) > last_fb and not m.fallback]
                return len(good) >= 40
            wait_until(recovered, 180.0, '40 steps without fallback after the restart')
        except Exception:
            out['error'] = traceback.format_exc()
        finally:
            out['nf'] = _nf(probe)
            out['masks'] = {int(m.step): np.asarray(m.grounded, bool)
                            for m in probe.get('/gait/yaw_targets')}
            out['status'] = probe.get('/sim/status')
            probe.close()
            out['returncodes'] = graph.stop()
            out['sim_log'] = graph.log('simulator')
    return out


def _ok(outage: dict) -> None:
    assert 'error' not in outage, outage['error'] + '\n' + outage['graph'].tails()


def _segments(nfs: list) -> tuple[list, list, list]:
    """(before, during, after) the fallback, by step."""
    nfs = sorted(nfs, key=lambda m: int(m.step))
    fb = [i for i, m in enumerate(nfs) if m.fallback]
    assert fb, 'no fallback step at all'
    return nfs[:fb[0]], nfs[fb[0]:fb[-1] + 1], nfs[fb[-1] + 1:]


@pytest.mark.timeout(600)
def test_lifted_links_drop_without_pitch_torques(outage) -> None:
    from snake_model.physics.robot import Robot
    _ok(outage)
    r = Robot(n=N)
    before, during, after = _segments(outage['nf'])
    assert before and not any(m.fallback for m in before)
    assert all(m.fallback for m in during), 'the fallback came and went during the outage'
    assert int(during[0].step) > outage['k_kill']
    lifted = 0
    for m in during:
        assert np.all(np.asarray(m.grounded, bool)), m.step
        np.testing.assert_allclose(m.p, np.full(N, r.m * r.g), rtol=1e-12, atol=0)
        lifted += not outage['masks'][int(m.step)].all()
    assert lifted, 'the masks of the outage steps lift no link: nothing dropped'


@pytest.mark.timeout(600)
def test_fallback_reported_once(outage) -> None:
    from diagnostic_msgs.msg import DiagnosticStatus
    _ok(outage)
    levels = [s.level for s in outage['status']]
    assert DiagnosticStatus.WARN in levels
    warn = next(s for s in outage['status'] if s.level == DiagnosticStatus.WARN)
    assert 'pitch torques' in warn.message
    warns = [ln for ln in outage['sim_log'].splitlines() if FALLBACK_WARN in ln]
    assert len(warns) == 1, warns
    assert sum(lv == DiagnosticStatus.WARN for lv in levels) == 1, levels
    # back to OK after the recovery
    i = levels.index(DiagnosticStatus.WARN)
    assert DiagnosticStatus.OK in levels[i + 1:]


@pytest.mark.timeout(600)
def test_restarted_torque_node_recovers_the_gait(outage) -> None:
    from snake_model.physics.robot import Robot
    _ok(outage)
    r = Robot(n=N)
    _, during, after = _segments(outage['nf'])
    assert len(after) >= 40
    assert not any(m.fallback for m in after)
    lifted = 0
    for m in after:
        g = np.asarray(m.grounded, bool)
        assert np.array_equal(g, outage['masks'][int(m.step)]), m.step
        assert abs(float(np.sum(m.p)) - r.n * r.m * r.g) <= 1e-9 * r.n * r.m * r.g
        lifted += not g.all()
    assert lifted > len(after) // 2, 'no lifted links after the recovery'
    assert outage['returncodes']['simulator'] == 0
