"""A foreign publisher on the simulator's predicted normal forces, a topic the planar engine
never publishes itself: the run is not clean (summary, launcher, analyze), its figures are its
own. The hostile node waits for discovery (its writer matched by the monitor), never for a time.
"""

from __future__ import annotations

import threading
from pathlib import Path

import pytest
from _graph_tools import CHECK, Probe, needs_graph

pytestmark = [needs_graph, pytest.mark.ros, pytest.mark.integration]

PERIODS = 30.0  # 3,770 steps of the check case: seconds for the hostile node to be matched


@pytest.mark.timeout(600)
def test_a_foreign_predicted_force_publisher_makes_the_run_not_clean(tmp_path: Path,
                                                                      domain: int) -> None:
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from sensor_msgs.msg import JointState
    from snake_bags.bag_analysis import read_run
    from snake_bags.run_figures import run_figures
    from snake_bringup.launcher import UncleanRunError, run_graph
    from snake_model.engine.case import Case
    from snake_model.engine.simulation import simulate
    from snake_msgs.msg import NormalForces

    qos = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)
    probe = Probe(domain, 'hostile')
    pub = probe.node.create_publisher(NormalForces, '/sim/predicted_normal_forces', qos)
    sent: list[int] = []
    latest: list = []

    def on_state(msg: JointState) -> None:
        latest[:] = [msg.header.stamp]

    def send() -> None:
        # every 20 ms once the monitor (the only subscriber) has matched this writer
        if not latest or pub.get_subscription_count() < 1:
            return
        fake = NormalForces(step=5, p=[1.0] * 16, grounded=[True] * 16)
        fake.header.stamp = latest[0]
        pub.publish(fake)
        sent.append(latest[0].sec)

    probe.node.create_subscription(JointState, '/sim/joint_states', on_state, qos)
    probe.node.create_timer(0.02, send)
    result: dict = {}

    def run() -> None:
        try:
            result['summary'] = run_graph(**CHECK, periods=PERIODS, run_dir=tmp_path / 'run',
                                          domain_id=domain, timeout=500)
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
    s = exc.summary
    assert any('foreign publisher /hostile on /sim/predicted_normal_forces' in f
               for f in s['faults']), s['faults']
    assert s['complete'] is True and s['clean'] is False
    # its figures are its own: the offline engine's, to the graph's stepping (test_graph_offline)
    ref = simulate(Case(**CHECK, periods=PERIODS))
    assert s['speed'] == pytest.approx(ref.speed, rel=5e-3)
    row = run_figures(read_run(tmp_path / 'run' / 'bag'))
    assert row['clean'] is False
    assert any('/sim/predicted_normal_forces' in f for f in row['faults']), row['faults']
