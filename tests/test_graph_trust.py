"""Nobody else's message counts: a foreign publisher on the run's topics, whatever it
sends and whenever, makes the run not clean -- in the summary, the launcher's exit code and
``analyze``, which agree -- and never changes the run's figures; a rule whose steps ground no
link gives infeasible steps, a run that ends with that status, never a hang.

Each attack runs in a node of the test process named ``hostile``, on the run's private domain;
it waits for discovery, never for a time: for the run's subscriptions in the graph where the
DDS guard is on (the default: the run's readers are in a partition of their own, so the hostile
writer is never matched with them, dds_guard.py), for its publisher matched with them where the
guard is off (the attacks then reach the nodes, whose own checks are tested).
"""

from __future__ import annotations

import json
import threading
from pathlib import Path

import pytest
from _graph_tools import CHECK, Probe, launcher, needs_graph, stamp_ns

pytestmark = [needs_graph, pytest.mark.ros, pytest.mark.integration]

PERIODS = 100.0  # 12,566 steps of the check case (about 12 s at a real-time factor of 10):
# time for the hostile node to be discovered (the attacks wait for it, never for a time)


def _latched(depth: int = 1000):
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
    return QoSProfile(depth=depth, reliability=ReliabilityPolicy.RELIABLE,
                      durability=DurabilityPolicy.TRANSIENT_LOCAL)


def _run_with(tmp_path: Path, domain: int, attack, guard: str = 'partition') -> tuple[dict, list]:
    """Run the check case through the launcher's run_graph (DDS guard ``guard``) while
    ``attack(probe, sent)`` sets up the hostile node; return (the summary of the
    UncleanRunError or the run, sent)."""
    from snake_bringup.launcher import UncleanRunError, run_graph
    probe = Probe(domain, 'hostile')
    sent: list = []
    attack(probe, sent)
    result: dict = {}

    def run() -> None:
        try:
            result['summary'] = run_graph(**CHECK, periods=PERIODS, run_dir=tmp_path / 'run',
                                          domain_id=domain, timeout=500, dds_guard=guard)
        except Exception as exc:  # noqa: BLE001 - inspected below
            result['error'] = exc
    t = threading.Thread(target=run)
    try:
        t.start()
        t.join(560)
    finally:
        probe.close()
    assert sent, f'the hostile node never got to send: {result}'
    exc = result.get('error')
    assert isinstance(exc, UncleanRunError), result
    assert exc.summary['dds_guard'] == guard, exc.summary.get('dds_guard')
    return exc.summary, sent


def _in_graph(probe: Probe, topic: str, nodes: set[str]) -> bool:
    """The graph lists a subscription of each of ``nodes`` on ``topic``."""
    return nodes <= {i.node_name for i in probe.node.get_subscriptions_info_by_topic(topic)}


def _foreign_on(faults: list[str], topic: str) -> bool:
    """A foreign writer on ``topic`` among the faults: named (its node known to the graph), or,
    where the run ended before the graph named it, counted unnamed (discovery.PublisherWatch)."""
    return any(f'foreign publisher /hostile on {topic}' in f
               or f'publisher of unknown node on {topic}' in f
               or f'unidentified publisher(s) on {topic}' in f for f in faults)


def _analyze_agrees(tmp_path: Path, summary: dict) -> list[str]:
    """analyze reads the bag: not clean, with the faults the monitor saw."""
    from snake_bags.bag_analysis import read_run
    from snake_bags.run_figures import run_figures
    run = read_run(tmp_path / 'run' / 'bag')
    row = run_figures(run)
    assert row['clean'] is False and row['complete'] is True, row['faults']
    monitor_saw = [f for f in summary['faults'] if ' exit ' not in f]
    assert set(monitor_saw) <= set(row['faults']), (monitor_saw, row['faults'])
    return row['faults']


@pytest.mark.timeout(600)
def test_a_foreign_state_publisher_does_not_fake_a_run(tmp_path, domain) -> None:
    """One /sim/joint_states and one /sim/cm_odom stamped at t_end, the CM
    100 m away, sent once the real run passed t = 1 s, the DDS guard off (the messages reach
    the monitor): the run is not clean (launcher and analyze), it ends at its own end with its
    own figures."""
    from nav_msgs.msg import Odometry
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from sensor_msgs.msg import JointState
    from snake_model.spec import run_time
    from snake_ros_common.message_fields import set_stamp
    t_end = run_time(PERIODS, CHECK['omega'])
    state_qos = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)

    def attack(probe: Probe, sent: list) -> None:
        js_pub = probe.node.create_publisher(JointState, '/sim/joint_states', state_qos)
        cm_pub = probe.node.create_publisher(Odometry, '/sim/cm_odom', state_qos)

        def on_state(msg) -> None:
            # once the monitor takes this node's messages (the count includes this node's own
            # subscription) and the real run passed t = 1 s
            if sent or stamp_ns(msg.header.stamp) < 1_000_000_000 or min(
                    js_pub.get_subscription_count(), cm_pub.get_subscription_count()) < 2:
                return
            fake = JointState(name=list(msg.name), position=list(msg.position),
                              velocity=list(msg.velocity), effort=list(msg.effort))
            set_stamp(fake.header.stamp, t_end)
            odom = Odometry()
            set_stamp(odom.header.stamp, t_end)
            odom.pose.pose.position.x = 100.0
            cm_pub.publish(odom)
            js_pub.publish(fake)
            sent.append(stamp_ns(msg.header.stamp))
        probe.node.create_subscription(JointState, '/sim/joint_states', on_state, state_qos)
        probe.node.create_subscription(Odometry, '/sim/cm_odom', lambda m: None, state_qos)

    s, _ = _run_with(tmp_path, domain, attack, guard='none')
    assert any('foreign publisher /hostile' in f for f in s['faults']), s['faults']
    assert s['returncodes']['simulator'] == 3, s['returncodes']  # and /sim/status said so
    assert s['complete'] is True and s['t_end'] == pytest.approx(t_end, abs=1e-9)
    from snake_model.engine.case import Case
    from snake_model.engine.simulation import simulate
    ref = simulate(Case(**CHECK, periods=PERIODS))  # the real run's figures, not the fake's
    assert s['speed'] == pytest.approx(ref.speed, rel=5e-3), (s['speed'], ref.speed)
    faults = _analyze_agrees(tmp_path, s)
    assert any('foreign publisher /hostile' in f for f in faults)


def _targets_ahead(first: int, last: int) -> list:
    """The check case's YawTargets of steps first..last as the gait computes them (its
    generator, the gait node's parameter defaults), each a valid message."""
    from _gait_messages import generator, step_message
    gen, out = generator(**{k: CHECK[k] for k in ('gait', 'alpha', 'omega')}), []
    while gen.next_step <= last:
        s = gen.next()
        if s.step >= first:
            out.append(step_message(s))
    return out


def _all_grounded_ahead(guard: str):
    """The attack: once the gait reached step 20, the targets of its steps k + 60 .. k + 99
    with every link grounded, published at once. Sent once the graph lists the simulator's,
    the torque node's and the monitor's subscriptions; with the guard off, once this writer
    is matched with them too (and with this node's own subscription: 4)."""
    from snake_msgs.msg import YawTargets
    run_nodes = {'simulator', 'torque', 'energy_monitor'}

    def attack(probe: Probe, sent: list) -> None:
        pub = probe.node.create_publisher(YawTargets, '/gait/yaw_targets', _latched())

        def ready() -> bool:
            return _in_graph(probe, '/gait/yaw_targets', run_nodes) and (
                guard != 'none' or pub.get_subscription_count() >= 4)

        def on_targets(msg) -> None:
            if sent or msg.step < 20 or not ready():
                return
            for y in _targets_ahead(msg.step + 60, msg.step + 99):
                y.grounded = [True] * 16
                pub.publish(y)
                sent.append(y.step)
        probe.node.create_subscription(YawTargets, '/gait/yaw_targets', on_targets,
                                       _latched())
    return attack


@pytest.mark.timeout(600)
def test_a_hostile_mask_ahead_of_the_gait_is_a_fault_everywhere(tmp_path, domain) -> None:
    """The targets of 40 steps with another mask (every link grounded),
    published ahead of the gait, the DDS guard off: the torque node, the monitor, the launcher
    and analyze all say not clean."""
    s, _ = _run_with(tmp_path, domain, _all_grounded_ahead('none'), guard='none')
    assert _foreign_on(s['faults'], '/gait/yaw_targets'), s['faults']
    assert s['returncodes']['torque'] == 3, s['returncodes']
    _analyze_agrees(tmp_path, s)


@pytest.mark.timeout(600)
def test_the_dds_guard_keeps_a_hostile_mask_from_every_node(tmp_path, domain) -> None:
    """The same attack with the DDS guard on (the default), sent once the graph lists the
    simulator's, the torque node's and the monitor's subscriptions: no node receives it. The
    simulator grounded, at each attacked step, exactly the links the gait's own rule grounds
    (its generator, computed here), the monitor recorded one command per step, and the run is
    still not clean everywhere (the graph names the writer)."""
    from snake_bags.bag_analysis import _read_messages, resolve_bag
    s, sent = _run_with(tmp_path, domain, _all_grounded_ahead('partition'))
    assert _foreign_on(s['faults'], '/gait/yaw_targets'), s['faults']
    assert s['returncodes']['torque'] == 3, s['returncodes']
    out = _read_messages(resolve_bag(tmp_path / 'run' / 'bag'))[0]
    said = [m.message for m in out['status']]
    assert not any('conflicting' in m for m in said), said  # no copy reached a node
    own = {y.step: list(y.grounded) for y in _targets_ahead(sent[0], sent[-1])}
    used = {m.step: list(m.grounded) for m in out['normal_forces'] if m.step in own}
    assert used == own and any(not all(g) for g in own.values())  # the gait's, not all-True
    steps = [y.step for y in out['yaw_targets']]
    assert len(steps) == len(set(steps))  # one command a step: the gait's
    assert {y.step: list(y.grounded) for y in out['yaw_targets'] if y.step in own} == own
    _analyze_agrees(tmp_path, s)


@pytest.mark.timeout(600)
def test_a_republished_target_with_other_metadata_is_a_conflict(tmp_path, domain) -> None:
    """The gait's own YawTargets republished with the same phi but another
    k_phi and lifting pattern, the DDS guard off: conflicts, not run-time changes; the run is
    not clean."""
    from snake_msgs.msg import YawTargets

    def attack(probe: Probe, sent: list) -> None:
        pub = probe.node.create_publisher(YawTargets, '/gait/yaw_targets', _latched())

        seen: dict = {}

        def on_targets(msg) -> None:
            # the copy of step k goes out once the gait's step k + 2 came: the gait's own step
            # k was then delivered first everywhere (one writer, in order), so the copy is the
            # second command of its step, whatever the timing (simulator, torque, monitor and
            # this node's own subscription: 4)
            seen[msg.step] = msg
            old = seen.pop(msg.step - 2, None)
            if old is None or len(sent) >= 42 or pub.get_subscription_count() < 4:
                return
            old.k_phi, old.lift_phase, old.lift_windows = 0.5, 1.0, 2
            pub.publish(old)
            sent.append(old.step)
        probe.node.create_subscription(YawTargets, '/gait/yaw_targets', on_targets,
                                       _latched())

    s, _ = _run_with(tmp_path, domain, attack, guard='none')
    assert _foreign_on(s['faults'], '/gait/yaw_targets'), (s['faults'], s.get('changes'))
    assert 'changes' not in s, s.get('changes')  # none happened
    assert s['k_phi'] == 1.0 and s['lift_windows'] == 1
    _analyze_agrees(tmp_path, s)


@pytest.mark.timeout(300)
def test_a_rule_with_steps_that_ground_no_link_ends_infeasible(tmp_path, domain) -> None:
    """Sinus lifting with 4 windows at phase 6.28 grounds no link at 2 steps
    of 3: those steps are infeasible (all links grounded, as offline), the run ends with that
    status and says so; no hang."""
    p = launcher(['--gait', 'sinus_lifting', '--alpha', '0.7', '--omega', '2',
                  '--lift-windows', '4', '--lift-phase', '6.28', '--k-phi', '0.5',
                  '--periods', '0.5', '--run-dir', str(tmp_path / 'run'),
                  '--domain-id', str(domain), '--json', '--timeout', '250'])
    out, err = p.communicate(timeout=280)
    assert p.returncode == 0, err[-3000:]
    s = json.loads(out.strip().splitlines()[-1])
    assert s['status'] == 'infeasible' and s['clean'] is True
    assert 0 < s['infeasible_steps'] <= s['steps'] and s['fallback_steps'] == 0
    assert 'infeasible' in err, err


def test_a_rule_that_never_grounds_a_link_is_refused_up_front(tmp_path) -> None:
    p = launcher(['--k-phi', '0.01', '--run-dir', str(tmp_path / 'run')])
    out, err = p.communicate(timeout=120)
    assert p.returncode == 2 and err.count('\n') == 1, err
    assert err.startswith('launcher: error: --k-phi:') and 'grounds no link' in err
    assert not (tmp_path / 'run').exists()


@pytest.mark.timeout(300)
def test_a_free_run_reads_as_what_it_was(tmp_path, domain) -> None:
    """A free run with 154 fallback steps in 126 read as clean (rc 0) and
    analyze read joint states past t_end. Now the exit code, the summary and analyze agree
    on clean (fallback within the mode's share) and on t_end, whatever the machine's load."""
    from snake_bags.bag_analysis import read_run
    from snake_bags.run_figures import run_figures
    from snake_ros_common.run_checks import FALLBACK_ALLOWED
    run_dir = tmp_path / 'run'
    p = launcher(['--mode', 'free_run', '--periods', '1', '--run-dir', str(run_dir),
                  '--domain-id', str(domain), '--timeout', '250'])
    _, err = p.communicate(timeout=280)
    s = json.loads((run_dir / 'summary.json').read_text())
    assert s['complete'] is True, err[-2000:]
    allowed = int(FALLBACK_ALLOWED['free_run'] * s['steps'])
    assert (p.returncode == 0) == s['clean'] == (s['fallback_steps'] <= allowed), (s, err)
    assert s['fallback_steps'] <= s['steps'] + 1
    row = run_figures(read_run(run_dir / 'bag'))
    assert row['clean'] == s['clean'] and row['t_end'] == pytest.approx(s['t_end'], abs=1e-9)


@pytest.mark.timeout(600)
def test_a_foreign_predicted_force_publisher_makes_the_run_not_clean(tmp_path, domain) -> None:
    """A foreign writer on /sim/predicted_normal_forces, a topic the planar engine never
    publishes itself, sending every 20 ms once the graph lists the monitor's subscription (the
    DDS guard on: none of it reaches the monitor): the run is not clean
    (summary, launcher, analyze) and its figures are its own (the offline engine's, to the
    graph's stepping: test_graph_offline)."""
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from sensor_msgs.msg import JointState
    from snake_model.engine.case import Case
    from snake_model.engine.simulation import simulate
    from snake_msgs.msg import NormalForces
    qos = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)

    def attack(probe: Probe, sent: list) -> None:
        pub = probe.node.create_publisher(NormalForces, '/sim/predicted_normal_forces', qos)
        latest: list = []

        def send() -> None:
            if latest and _in_graph(probe, '/sim/predicted_normal_forces', {'energy_monitor'}):
                fake = NormalForces(step=5, p=[1.0] * 16, grounded=[True] * 16)
                fake.header.stamp = latest[0]
                pub.publish(fake)
                sent.append(latest[0].sec)
        probe.node.create_subscription(JointState, '/sim/joint_states',
                                       lambda m: latest.__setitem__(slice(None),
                                                                    [m.header.stamp]), qos)
        probe.node.create_timer(0.02, send)

    s, _ = _run_with(tmp_path, domain, attack)
    assert _foreign_on(s['faults'], '/sim/predicted_normal_forces'), s['faults']
    assert s['complete'] is True and s['clean'] is False
    ref = simulate(Case(**CHECK, periods=PERIODS))
    assert s['speed'] == pytest.approx(ref.speed, rel=5e-3)
    faults = _analyze_agrees(tmp_path, s)
    assert any('/sim/predicted_normal_forces' in f for f in faults), faults
