"""The launcher against hostile but fair use: bad input refused before anything
starts, children that die with the launcher whatever kills it, runs cut short or corrupted by a
second publisher never reported as a clean result, Ctrl-C, read-only HOME, unique run folders."""

from __future__ import annotations

import json
import math
import os
import signal
import threading
import time
from pathlib import Path

import numpy as np
import pytest
from _graph_tools import CHECK, Probe, launcher, needs_graph, pids_with, wait_until

pytestmark = [needs_graph, pytest.mark.ros, pytest.mark.integration]

LONG = ['--periods', '200']  # 25,000 control steps: minutes; never reaches its end here


@pytest.mark.parametrize('args, flag', [
    (['--periods', '0'], '--periods'),
    (['--periods', '1e308'], '--periods'),
    (['--periods', 'nan'], '--periods'),
    (['--omega', '1e-300'], '--omega'),  # spec.RANGES, as offline
    (['--c-xo', '0', '--c-yo', '0'], '--c-xo'),
    (['--k-phi', '0.01'], '--k-phi'),  # grounds no link at any step
    (['--omega', '1e308'], '--omega'),
    (['--alpha', '9'], '--alpha'),
    (['--T', '1e308'], '--T'),
    (['--links', '3'], '--links'),
    (['--control-period', '0'], '--control-period'),
    (['--c-xo', '1e308', '--c-yo', '0.5'], '--c-xo'),
    (['--timeout', '-1'], '--timeout'),
    (['--gait', 'crawl'], '--gait'),
    (['--domain-id', '999'], '--domain-id'),
    (['--run-dir', '/sys/snake-run'], '--run-dir'),  # read-only, even for root
    (['--run-dir', '/dev/null/run'], '--run-dir'),
])
def test_bad_input_is_one_line_and_exit_2_before_anything_starts(args, flag, tmp_path) -> None:
    run_dir = tmp_path / 'run'
    argv = ['--run-dir', str(run_dir), *args]
    p = launcher(argv)
    out, err = p.communicate(timeout=60)
    assert p.returncode == 2, (argv, p.returncode, err)
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith('launcher: error: '), err
    assert flag in lines[0] and 'Traceback' not in err and out == ''
    if '--run-dir' not in args:
        assert not run_dir.exists(), 'the run started before the input was checked'


def _start_long_run(tmp_path: Path, domain: int, env: dict | None = None):
    run_dir = tmp_path / 'run'
    p = launcher(['--run-dir', str(run_dir), '--domain-id', str(domain), *LONG], env=env)
    wait_until(lambda: len(pids_with(str(run_dir), (p.pid,))) >= 4 or p.poll() is not None,
               60.0,
               'the four nodes')
    assert p.poll() is None, p.communicate()
    # the run is under way: the simulator has stepped
    wait_until(lambda: (run_dir / 'bag').exists(), 60.0, 'the bag')
    return p, run_dir


@pytest.mark.timeout(300)
@pytest.mark.parametrize('sig', [signal.SIGTERM, signal.SIGKILL])
def test_nodes_die_with_the_launcher(sig, tmp_path, domain) -> None:
    p, run_dir = _start_long_run(tmp_path, domain)
    nodes = pids_with(str(run_dir), (p.pid,))
    assert len(nodes) == 4, nodes
    p.send_signal(sig)
    p.wait(60)
    try:
        wait_until(lambda: not pids_with(str(run_dir)), 30.0, 'the nodes to exit')
    finally:
        for pid in pids_with(str(run_dir)):  # leave nothing behind, even when failing
            os.kill(pid, signal.SIGKILL)
    if sig == signal.SIGTERM:
        assert p.returncode == 128 + signal.SIGTERM
        err = p.stderr.read()
        assert 'Traceback' not in err and 'SIGTERM: stopping the nodes' in err, err


@pytest.mark.timeout(300)
def test_ctrl_c_exits_130_without_traceback(tmp_path, domain) -> None:
    p, run_dir = _start_long_run(tmp_path, domain)
    p.send_signal(signal.SIGINT)
    out, err = p.communicate(timeout=60)
    assert p.returncode == 130, err
    assert 'Traceback' not in err and 'interrupted' in err and 'speed' not in out
    wait_until(lambda: not pids_with(str(run_dir)), 30.0, 'the nodes to exit')


@pytest.mark.timeout(300)
def test_a_run_cut_short_is_not_a_result(tmp_path, domain) -> None:
    p, run_dir = _start_long_run(tmp_path, domain)
    monitor = [pid for pid in pids_with(str(run_dir), (p.pid,))
               if any(a.endswith(b'/energy_monitor') for a in
                      Path(f'/proc/{pid}/cmdline').read_bytes().split(b'\0')[:2])]
    assert len(monitor) == 1
    time.sleep(1.0)
    os.kill(monitor[0], signal.SIGTERM)
    out, err = p.communicate(timeout=120)
    assert p.returncode == 1, (out, err)
    assert 'not clean' in err and 'cut short' in err and 'speed' not in out
    summary = json.loads((run_dir / 'summary.json').read_text())
    assert summary['complete'] is False and summary['clean'] is False
    assert any('cut short' in f for f in summary['faults'])


@pytest.mark.timeout(300)
def test_read_only_home_runs_with_logs_in_the_run_folder(tmp_path, domain) -> None:
    env = dict(os.environ, HOME='/sys/snake-home')  # cannot be created, even by root
    env.pop('ROS_LOG_DIR', None)
    env.pop('ROS_HOME', None)
    run_dir = tmp_path / 'run'
    p = launcher(['--run-dir', str(run_dir), '--domain-id', str(domain), '--periods', '0.2'],
                 env=env)
    out, err = p.communicate(timeout=240)
    assert p.returncode == 0, err
    assert (run_dir / 'logs' / 'ros').is_dir()


def test_two_runs_in_one_second_get_their_own_folders(tmp_path) -> None:
    from snake_bringup.launcher import new_run_dir
    dirs = {new_run_dir(tmp_path) for _ in range(20)}
    assert len(dirs) == 20 and all(d.is_dir() for d in dirs)


@pytest.mark.timeout(400)
def test_a_second_publisher_is_refused_and_the_run_is_not_clean(tmp_path, domain) -> None:
    """A node republishes real YawTargets with phi + 0.05 for 30 steps; the
    commands are refused, and the run says so (exit codes, faults, /sim/status). With the DDS
    guard off: the copies then reach the nodes, whose own checks are tested. 100 periods
    (about 12 s at the graph's real-time factor of 10): the hostile node has time to be
    discovered even on a loaded machine."""
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
    from rosgraph_msgs.msg import Clock
    from snake_bringup.launcher import UncleanRunError, run_graph
    from snake_msgs.msg import YawTargets

    probe = Probe(domain, 'hostile')
    qos = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)
    pub = probe.node.create_publisher(YawTargets, '/gait/yaw_targets', qos)
    sent = []

    progress = probe.node.create_publisher(Clock, '/clock', 10)

    bogus = []

    def corrupt(msg) -> None:
        # progress that never was (a clock 10^6 s ahead), once the gait and the monitor take
        # it: the gait may catch up by a bounded burst only, and the run still ends on its own
        # clock. Sent 20 times: the gait keeps only the latest clock (depth 1)
        if len(bogus) < 20 and msg.step >= 20 and progress.get_subscription_count() >= 2:
            bad = Clock()
            bad.clock.sec = 10**6
            progress.publish(bad)
            bogus.append(msg.step)
        # once the simulator, the torque node and the monitor all take this publisher's
        # messages (discovery may lag under load), 30 consecutive steps are corrupted; the
        # count includes this node's own subscription: 4
        if len(sent) < 30 and msg.step not in sent and pub.get_subscription_count() >= 4:
            msg.phi = (np.asarray(msg.phi) + 0.05).tolist()
            pub.publish(msg)
            sent.append(msg.step)
    probe.node.create_subscription(YawTargets, '/gait/yaw_targets', corrupt, qos)
    result: dict = {}

    def run() -> None:
        try:
            result['summary'] = run_graph(**CHECK, periods=100.0, run_dir=tmp_path / 'run',
                                          domain_id=domain, timeout=300, dds_guard='none')
        except Exception as exc:  # noqa: BLE001 - inspected below
            result['error'] = exc
    t = threading.Thread(target=run)
    try:
        t.start()
        t.join(360)
    finally:
        probe.close()
    assert sent, 'the hostile node never saw a target'
    exc = result.get('error')
    assert isinstance(exc, UncleanRunError), result
    faults = exc.summary['faults']
    assert any('conflicting or foreign commands refused' in f for f in faults), faults
    assert any('foreign publisher /hostile on /gait/yaw_targets' in f for f in faults), faults
    assert exc.summary['clean'] is False
    on_disk = json.loads((tmp_path / 'run' / 'summary.json').read_text())
    assert on_disk['clean'] is False and on_disk['faults'] == faults
    from _graph_tools import read_bag
    msgs, _ = read_bag(tmp_path / 'run' / 'bag')
    levels = [m.level if isinstance(m.level, int) else m.level[0] for m in msgs['/sim/status']]
    errors = [m.message for m, lv in zip(msgs['/sim/status'], levels, strict=True) if lv == 2]
    assert any('conflicting' in e for e in errors) and any(
        'foreign publisher /hostile' in e for e in errors), errors
    assert math.isfinite(exc.summary['speed']) and exc.summary['complete'] is True
    assert bogus, 'the bogus clock was never sent'
    assert any('foreign publisher /hostile on /clock' in f for f in faults), faults
    gait_log = (tmp_path / 'run' / 'logs' / 'gait.log').read_text()
    assert 'past the published steps' in gait_log
