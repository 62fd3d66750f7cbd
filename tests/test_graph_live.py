"""A running lockstep graph, driven by the test step by step (one graph for the module):

1. a run-time parameter set of alpha = 9.0 on /gait is refused with a reason naming the range;
2. gait -> sinus_lifting, then omega 5 -> 3, at run time: no jump in the joint angles;
3. malformed YawTargets / PitchTorques (wrong lengths, NaN) are dropped with a warning and the
   nodes keep running;
4. SIGINT to the energy monitor mid-run leaves a readable bag and an incomplete summary.
"""

from __future__ import annotations

import json
import math
import signal
import traceback
from pathlib import Path

import numpy as np
import pytest
from _graph_tools import (
    ManualGraph,
    Probe,
    endless_params,
    expected_mask,
    needs_graph,
    read_bag,
    reserve_domain,
    wait_until,
)

pytestmark = [needs_graph, pytest.mark.ros, pytest.mark.integration]

N = 16
DT = 0.01
OMEGA0, OMEGA1 = 5.0, 3.0
FAR = 150  # malformed messages for a step this far ahead of the simulator
SLOW_H = 2e-5  # integration_step [s] while they go in


def _latest_step(probe: Probe) -> int:
    nfs = probe.get('/sim/normal_forces')
    return int(nfs[-1].step) if nfs else -1


def _wait_step(graph: ManualGraph, probe: Probe, k: int, timeout: float = 120.0,
               may_be_dead: tuple[str, ...] = ()) -> int:
    def cond():
        dead = [n for n in graph.dead() if n not in may_be_dead]
        if dead:
            raise RuntimeError(f'{dead} exited\n{graph.tails()}')
        return _latest_step(probe) >= k
    wait_until(cond, timeout, f'/sim/normal_forces step {k}')
    return _latest_step(probe)


def _bad_yaw_targets(step: int) -> list:
    from snake_msgs.msg import YawTargets
    out = []
    for k, (size, value) in enumerate(((3, 0.1), (N - 1, math.nan))):
        m = YawTargets(step=step + k, gait='sidewinding', alpha=1.0, omega=OMEGA0, t_shape=2.0,
                       k_phi=1.0, phase=0.0, time=(step + k) * DT, dt=DT, last=False)
        m.phi = m.phi_dot = m.phi_ddot = m.phi_hold = [value] * size
        out.append(m)
    return out


def _bad_pitch_torques(step: int) -> list:
    from snake_msgs.msg import PitchTorques
    out = []
    for k, tau in enumerate(([0.0] * 3, [math.nan] * (N - 1))):
        m = PitchTorques(step=step + k, status=PitchTorques.STATUS_SOLVED)
        m.phi = [0.0] * (N - 1)
        m.grounded = [True] * N
        m.tau_hat, m.n_roll, m.f = tau, [0.0] * (N - 1), [0.0] * (N - 1)
        m.p = [0.0] * N
        out.append(m)
    return out


def _matched_publisher(probe: Probe, topic: str, msg_type):
    """A publisher on ``topic`` matched with every subscriber in the graph."""
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
    qos = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)
    pub = probe.node.create_publisher(msg_type, topic, qos)
    wait_until(lambda: pub.get_subscription_count() >= max(
        2, len(probe.node.get_subscriptions_info_by_topic(topic))), 30.0,
        f'subscribers of {topic}')
    return pub


@pytest.fixture(scope='module')
def live(tmp_path_factory) -> dict:
    """Run the scripted scenario once; every phase records what it saw (or its error)."""
    from diagnostic_msgs.msg import DiagnosticStatus
    from rclpy.duration import Duration
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
    from snake_msgs.msg import NormalForces, PitchTorques, YawTargets

    run_dir = Path(tmp_path_factory.mktemp('live')) / 'run'
    out: dict = {'errors': {}, 'run_dir': run_dir}
    reliable = QoSProfile(depth=10000, reliability=ReliabilityPolicy.RELIABLE)
    latched = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL)

    def phase(name, fn):
        if out['errors']:
            out['errors'][name] = 'skipped: an earlier phase failed'
            return
        try:
            fn()
        except Exception:
            out['errors'][name] = traceback.format_exc()

    with reserve_domain() as d:
        graph = ManualGraph(run_dir, d, endless_params(run_dir))
        probe = Probe(d)
        out['graph'] = graph
        try:
            probe.subscribe('/sim/normal_forces', NormalForces, reliable)
            probe.subscribe('/sim/status', DiagnosticStatus, latched)
            probe.subscribe('/torque/pitch_torques', PitchTorques, reliable)
            graph.start_all()

            def start():
                _wait_step(graph, probe, 20, timeout=180.0)

            def refuse():
                out['refused'] = probe.set_parameters('gait', {'alpha': 9.0})
                out['alpha_after'] = probe.get_parameters('gait', ['alpha'])[0]

            def change():
                k = _wait_step(graph, probe, _latest_step(probe) + 30)
                out['set_gait'] = probe.set_parameters('gait', {'gait': 'sinus_lifting'})
                out['set_gait_at'] = k
                k = _wait_step(graph, probe, _latest_step(probe) + 60)
                out['set_omega'] = probe.set_parameters('gait', {'omega': OMEGA1})
                out['set_omega_at'] = k
                _wait_step(graph, probe, _latest_step(probe) + 60)

            def bad():
                yaw_pub = _matched_publisher(probe, '/gait/yaw_targets', YawTargets)
                pt_pub = _matched_publisher(probe, '/torque/pitch_torques', PitchTorques)
                # Slow the simulator down (tiny RK4 sub-steps) and let the gait run further
                # ahead, so that the valid pitch torques of step `near` are in the
                # simulator's queue seconds before the malformed ones.
                h0 = probe.get_parameters('simulator', ['integration_step'])[0]
                assert probe.set_parameters('simulator',
                                            {'integration_step': SLOW_H})[0].successful
                assert probe.set_parameters('gait', {'lookahead': 60})[0].successful
                k = _latest_step(probe)
                near, far = k + 40, k + FAR
                wait_until(lambda: any(int(m.step) >= near
                                       for m in probe.get('/torque/pitch_torques')),
                           30.0, f'PitchTorques {near}')
                out['bad_steps'] = (near, far)
                out['gap_when_sent'] = near - _latest_step(probe)
                for m in _bad_yaw_targets(far):  # steps ahead of everything
                    yaw_pub.publish(m)
                bad_near, bad_far = _bad_pitch_torques(far + 2)
                bad_near.step = near  # a step whose valid torques are in already
                pt_pub.publish(bad_near)
                pt_pub.publish(bad_far)
                wait_until(lambda: yaw_pub.wait_for_all_acked(Duration(seconds=1))
                           and pt_pub.wait_for_all_acked(Duration(seconds=1)), 30.0,
                           'the malformed messages acknowledged')
                # the slowed simulator answers after the steps queued before the request
                # (up to 60 of SLOW_H sub-steps each): minutes on a loaded machine
                assert probe.set_parameters('gait', {'lookahead': 4})[0].successful
                assert probe.set_parameters('simulator', {'integration_step': h0},
                                            timeout=300.0)[0].successful
                _wait_step(graph, probe, far + 20)
                out['alive_after_bad'] = {n: graph.alive(n) for n in graph.procs}
                out['sim_answers'] = probe.get_parameters('simulator', ['c_yo'])[0]

            def interrupt():
                k = _latest_step(probe)
                graph.signal('energy_monitor', signal.SIGINT)
                out['monitor_rc'] = graph.wait('energy_monitor', 60.0)
                out['interrupt_at'] = k
                out['sim_kept_going'] = _wait_step(graph, probe, k + 5,
                                                    may_be_dead=('energy_monitor',)) > k

            for name, fn in (('start', start), ('refuse', refuse), ('change', change),
                             ('bad', bad), ('interrupt', interrupt)):
                phase(name, fn)
        finally:
            out['nf'] = probe.get('/sim/normal_forces')
            out['status'] = probe.get('/sim/status')
            probe.close()
            out['returncodes'] = graph.stop()
            out['logs'] = {n: graph.log(n) for n in graph.procs}
    bag = run_dir / 'bag'
    try:
        out['bag_msgs'], out['bag_counts'] = read_bag(bag)
    except Exception:
        out['errors']['read_bag'] = traceback.format_exc()
    return out


def _ok(live: dict, *phases: str) -> None:
    for p in phases:
        assert p not in live['errors'], f'phase {p} failed:\n{live["errors"][p]}\n' \
            + live['graph'].tails()


def _genuine(msgs: list, length: int) -> dict[int, object]:
    """Messages of the nodes (the test's malformed ones left out), by step."""
    out = {}
    for m in msgs:
        if len(m.phi) == length and np.all(np.isfinite(m.phi)):
            assert int(m.step) not in out, f'step {m.step} twice'
            out[int(m.step)] = m
    return out


@pytest.mark.timeout(600)
def test_runtime_alpha_out_of_range_refused(live) -> None:
    _ok(live, 'start', 'refuse')
    (res,) = live['refused']
    assert not res.successful
    assert 'alpha' in res.reason and '(0, 2)' in res.reason, res.reason
    assert live['alpha_after'] == 1.0
    assert 'refused' in live['logs']['gait']
    _ok(live, 'read_bag')
    yts = _genuine(live['bag_msgs']['/gait/yaw_targets'], N - 1)
    assert {m.alpha for m in yts.values()} == {1.0}


@pytest.mark.timeout(600)
def test_gait_change_at_run_time_without_jump(live) -> None:
    from snake_model.gait.serpenoid import phi_max
    _ok(live, 'start', 'change', 'read_bag')
    assert all(r.successful for r in live['set_gait'] + live['set_omega'])
    yts = _genuine(live['bag_msgs']['/gait/yaw_targets'], N - 1)
    steps = sorted(yts)
    assert steps == list(range(steps[0], steps[-1] + 1)) and steps[0] == 0
    k_gait = min(k for k in steps if yts[k].gait == 'sinus_lifting')
    k_omega = min(k for k in steps if yts[k].omega == OMEGA1)
    assert 0 < k_gait < k_omega
    assert all(yts[k].gait == ('sinus_lifting' if k >= k_gait else 'sidewinding')
               for k in steps)
    assert all(yts[k].omega == (OMEGA1 if k >= k_omega else OMEGA0) for k in steps)
    # the summary's labels say what ran, from which step
    summary = json.loads((live['run_dir'] / 'summary.json').read_text())
    assert summary['gait'] == 'sidewinding' and summary['omega'] == OMEGA0
    changes = summary['changes']
    assert changes[0]['step'] == k_gait and changes[0]['gait'] == 'sinus_lifting'
    assert changes[1]['step'] == k_omega and changes[1]['omega'] == OMEGA1
    assert len(changes) == 2, changes
    # the phase integrates omega: continuous through the change
    for a, b in zip(steps, steps[1:], strict=False):
        assert math.isclose(yts[b].phase, yts[a].phase + yts[a].omega * yts[a].dt,
                            rel_tol=0, abs_tol=1e-9), a
    # masks by each step's own gait criterion (sinus_lifting: k_phi 0.92)
    masks = {int(m.step): m for m in live['bag_msgs']['/gait/yaw_targets']
             if len(m.grounded) == N}
    # the graph is stopped mid-run: the last targets may be in the bag before their masks
    missing = [k for k in steps if k not in masks]
    assert all(k > max(masks) for k in missing), missing
    wrong = [k for k in steps if k in masks and not np.array_equal(
        np.asarray(masks[k].grounded, bool), expected_mask(yts[k]))]
    assert not wrong, f'masks differ from the criteria at steps {wrong[:10]}'
    assert yts[k_gait].k_phi == 0.92
    # joint angles: commanded and simulated, step to step, around each change
    bound = 1.5 * OMEGA0 * DT * phi_max(1.0, 2.0, N)
    phi_cmd = np.array([yts[k].phi for k in steps])
    js = sorted(live['bag_msgs']['/sim/joint_states'],
                key=lambda m: (m.header.stamp.sec, m.header.stamp.nanosec))
    phi_sim = np.array([np.asarray(m.position)[:N - 1] for m in js])
    assert phi_sim.shape[0] >= k_omega + 40
    for k_change in (k_gait, k_omega):
        lo, hi = k_change - 30, k_change + 30
        before = np.abs(np.diff(phi_cmd[max(0, k_change - 60):k_change], axis=0)).max()
        for name, phi in (('YawTargets.phi', phi_cmd), ('JointState.position', phi_sim)):
            jump = np.abs(np.diff(phi[lo:hi], axis=0)).max()
            assert jump <= bound, (name, k_change, jump, bound)
            assert jump <= 1.5 * before, (name, k_change, jump, before)
    end = live['bad_steps'][0] - 5 if 'bad_steps' in live else math.inf
    nfs = [m for m in live['nf'] if k_gait <= int(m.step) < end]
    assert nfs and not any(m.fallback for m in nfs), 'fallback after the gait change'


@pytest.mark.timeout(600)
def test_malformed_messages_dropped_with_warning(live) -> None:
    _ok(live, 'start', 'bad')
    near, s = live['bad_steps']
    assert all(live['alive_after_bad'].values()), live['alive_after_bad']
    assert live['sim_answers'] == 0.5  # the simulator still answers its parameter service
    nfs = {int(m.step): m for m in live['nf']}
    around = [k for k in range(near - 5, s + 15) if k in nfs]
    assert len(around) >= s - near + 15, 'the simulator stopped stepping after bad messages'
    fell_back = [k for k in around if nfs[k].fallback]
    assert not fell_back, f'malformed pitch torques replaced valid ones: fallback at {fell_back}'
    sim, torque = live['logs']['simulator'], live['logs']['torque']
    tails = live['graph'].tails()
    assert 'dropped /gait/yaw_targets' in sim, f'simulator: no warning for bad YawTargets\n{tails}'
    assert 'dropped /gait/yaw_targets' in torque, f'torque: no warning for bad YawTargets\n{tails}'
    assert 'dropped /torque/pitch_torques' in sim, \
        f'simulator: no warning for bad PitchTorques (steps {near}, {s + 2})\n{tails}'
    for log in (sim, torque):
        assert 'Traceback' not in log


@pytest.mark.timeout(600)
def test_sigint_to_monitor_leaves_readable_bag(live) -> None:
    from snake_bags.bag_analysis import read_run
    _ok(live, 'start', 'interrupt', 'read_bag')
    assert live['monitor_rc'] == 0, live['logs']['energy_monitor'][-2000:]
    assert live['sim_kept_going']
    summary = json.loads((live['run_dir'] / 'summary.json').read_text())
    assert summary['complete'] is False
    msgs, counts = live['bag_msgs'], live['bag_counts']
    assert {t: len(m) for t, m in msgs.items()} == counts
    assert counts == summary['counts'], ('bag', counts, 'summary', summary['counts'])
    k = live['interrupt_at']
    for topic in ('/sim/joint_states', '/sim/normal_forces', '/energy/state',
                  '/gait/yaw_targets', '/torque/pitch_torques'):
        assert counts.get(topic, 0) >= k - 5, (topic, counts.get(topic), k)
    run = read_run(live['run_dir'] / 'bag')
    assert run.t.size == counts['/sim/joint_states']
    assert math.isclose(summary['E_total'], run.energy.e_total[-1], rel_tol=1e-12), \
        (summary['E_total'], run.energy.e_total[-1])
