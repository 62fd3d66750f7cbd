"""The run's bag holds every message the nodes published (contract: each node writes
{"/topic": n} to <run_dir>/logs/<node>.counts.json on shutdown; run_graph returns them under
``published``)."""

from __future__ import annotations

import json
from collections import Counter
from pathlib import Path

import pytest
from _graph_tools import decimated_stamps, needs_graph, sim_param_default, stamp_ns

pytestmark = [needs_graph, pytest.mark.ros, pytest.mark.integration]

NODES = ('simulator', 'gait', 'torque', 'energy_monitor')
TOPICS = {'/clock', '/gait/yaw_targets', '/torque/pitch_torques',
          '/sim/joint_states', '/sim/normal_forces', '/sim/base_odom', '/sim/cm_odom',
          '/sim/markers', '/sim/status', '/energy/state', '/joint_states', '/tf', '/tf_static',
          '/robot_description'}


def _merge(published: dict) -> dict[str, int]:
    """{topic: n}, from {topic: n} or {node: {topic: n}}."""
    total: Counter = Counter()
    for key, value in published.items():
        if isinstance(value, dict):
            total.update({t: int(n) for t, n in value.items()})
        else:
            total[key] += int(value)
    return dict(total)


@pytest.mark.timeout(400)
def test_bag_opens_and_is_consistent(check_run) -> None:
    msgs, counts = check_run['msgs'], check_run['counts']
    assert TOPICS <= set(counts)
    assert {t: len(m) for t, m in msgs.items()} == counts  # metadata = what is in it
    assert counts == check_run['summary']['counts']  # = what the monitor wrote
    steps = check_run['summary']['steps']
    views = ('/sim/cm_odom', '/joint_states', '/tf')  # at the view rate
    for t in TOPICS - {'/sim/markers', '/sim/status', '/clock', '/sim/base_odom', '/tf_static',
                       '/robot_description', *views}:
        assert counts[t] == steps + 1, t
    stamps = [stamp_ns(m.header.stamp) for m in msgs['/sim/joint_states']]
    assert counts['/sim/base_odom'] == len(decimated_stamps(  # every 0.05 s of sim time
        stamps, sim_param_default('base_odom_period')))
    for t in views:  # the first and the closing state, and every 1/view_rate in between
        assert counts[t] == len(decimated_stamps(stamps, 1.0 / sim_param_default('view_rate')))
        assert counts[t] < steps + 1, t
    assert counts['/tf_static'] == counts['/robot_description'] == 1  # latched, once


@pytest.mark.timeout(400)
def test_per_node_publish_counts_written(check_run) -> None:
    logs = Path(check_run['summary']['run_dir']) / 'logs'
    missing = [n for n in NODES if not (logs / f'{n}.counts.json').is_file()]
    assert not missing, f'no <run_dir>/logs/<node>.counts.json for {missing}'
    total: Counter = Counter()
    for n in NODES:
        data = json.loads((logs / f'{n}.counts.json').read_text())
        assert isinstance(data, dict) and all(k.startswith('/') for k in data), (n, data)
        total.update({t: int(v) for t, v in data.items()})
    assert TOPICS <= set(total)
    if 'published' in check_run['summary']:  # test_bag_holds_every_published_message
        assert dict(total) == _merge(check_run['summary']['published'])


@pytest.mark.timeout(400)
def test_bag_holds_every_published_message(check_run) -> None:
    s = check_run['summary']
    assert 'published' in s, 'run_graph returns no "published" counts'
    published = _merge(s['published'])
    assert TOPICS <= set(published), sorted(TOPICS - set(published))
    bag = check_run['counts']
    diff = {t: (n, bag.get(t, 0)) for t, n in published.items() if bag.get(t, 0) != n}
    assert not diff, f'topic: (published, in bag) differ: {diff}'
