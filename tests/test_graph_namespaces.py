"""Two snakes in one graph: one ROS_DOMAIN_ID, two namespaces, two gaits, run at the same time
to completion. Each bag holds its own snake's topics only (its clock and tf too), the bag reader
finds the namespace, and each result equals the same case run alone in the root namespace."""

from __future__ import annotations

import threading
from pathlib import Path

import pytest
from _graph_tools import needs_graph

pytestmark = [needs_graph, pytest.mark.ros, pytest.mark.integration]

NUMBERS = ('t_end', 'steps', 'speed', 'efficiency', 'E_total', 'E_yaw', 'E_pitch',
           'distance', 'cm_start', 'cm_end', 'e_yaw', 'e_pitch', 'fallback_steps', 'complete')
SNAKES = {'/snake1': dict(gait='sidewinding', alpha=1.0, omega=5.0, c_xo=0.1, c_yo=0.5),
          '/snake2': dict(gait='sinus_lifting', alpha=0.8, omega=4.0, c_xo=0.1, c_yo=0.5)}
PERIODS = 1.0


def _run(case: dict, run_dir: Path, domain: int, namespace: str = '') -> dict:
    from snake_bringup.launcher import run_graph
    return run_graph(**case, periods=PERIODS, run_dir=run_dir, domain_id=domain, timeout=400,
                     namespace=namespace)


@pytest.mark.timeout(900)
def test_two_snakes_share_a_graph(tmp_path: Path, domain: int) -> None:
    from rosbags.highlevel import AnyReader
    from snake_bags.bag_analysis import read_run
    together: dict[str, dict] = {}
    errors: list[BaseException] = []

    def one(ns: str) -> None:
        try:
            together[ns] = _run(SNAKES[ns], tmp_path / ns.strip('/'), domain, ns)
        except BaseException as exc:  # noqa: BLE001 - re-raised in the test's thread
            errors.append(exc)

    threads = [threading.Thread(target=one, args=(ns,)) for ns in SNAKES]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    if errors:
        raise errors[0]
    for ns, s in together.items():
        assert s['namespace'] == ns and s['complete'] and s['clean']
        with AnyReader([Path(s['bag'])]) as reader:
            topics = {c.topic for c in reader.connections}
        assert all(t.startswith(ns + '/') for t in topics), sorted(topics)
        assert {f'{ns}/clock', f'{ns}/tf', f'{ns}/tf_static', f'{ns}/robot_description',
                f'{ns}/joint_states', f'{ns}/sim/joint_states'} <= topics
        run = read_run(s['bag'])
        assert run.namespace == ns and run.complete and run.gait == SNAKES[ns]['gait']
        alone = _run(SNAKES[ns], tmp_path / f'alone{ns.strip("/")}', domain)
        assert alone['namespace'] == ''
        diff = [k for k in NUMBERS if alone[k] != s[k]]
        assert not diff, {k: (alone[k], s[k]) for k in diff}


@pytest.mark.timeout(400)
def test_free_run_in_a_namespace_reads_its_own_clock(tmp_path: Path, domain: int) -> None:
    """Free-run: the gait runs on sim time, whose /clock rclpy subscribes absolutely; under a
    namespace the launcher remaps it to the snake's own clock, so the run reaches its end."""
    from snake_bringup.launcher import UncleanRunError, run_graph
    try:
        s = run_graph(**SNAKES['/snake1'], periods=0.5, mode='free_run',
                      run_dir=tmp_path / 'run', domain_id=domain, timeout=300,
                      namespace='/snake1')
    except UncleanRunError as exc:  # free-run steps in wall time: on a loaded machine pitch
        s = exc.summary  # torques come late and steps fall back (a fault, reported as one),
        assert all('fell back' in f for f in s['faults']), s['faults']  # not the clock's doing
    assert s['complete'] and s['namespace'] == '/snake1'
    cmd = (Path(s['run_dir']) / 'logs' / 'gait.cmd').read_text()
    assert '/clock:=/snake1/clock' in cmd and '__ns:=/snake1' in cmd
    # the gait's sim-time timer ran: a target per step, not only the first lookahead ones
    # (without the remap its clock stays at 0 and the simulator extrapolates the last target)
    assert s['published']['gait']['/snake1/gait/yaw_targets'] >= s['steps'] // 2
