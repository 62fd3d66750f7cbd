"""The parameters of one run (graph_params) and the launcher's process handling (processes)."""

import math
import os
import signal
import subprocess
import sys
import time

import pytest
from snake_bringup.graph_params import (
    MAX_STEPS,
    check_graph_params,
    check_run,
    graph_params,
    run_steps,
)
from snake_bringup.processes import command
from snake_ros_common.parameters import ParameterError


def params(**kw):
    a = dict(gait='sidewinding', alpha=1.0, omega=5.0, c_xo=0.1, c_yo=0.5, T=2.0, links=16,
             periods=2.1, control_period=0.01, mode='lockstep', bag_path='/tmp/b',
             summary_path='/tmp/s.json', storage='mcap')
    a.update(kw)
    return graph_params(**a), a['periods']


def test_one_builder_for_the_launcher_and_the_launch_file() -> None:
    p, _ = params()
    assert p['gait']['duration'] == pytest.approx(2.1 * 2 * math.pi / 5.0)
    assert p['energy_monitor']['duration'] == p['gait']['duration']
    assert p['torque']['use_sim_time'] is False  # the two had drifted
    assert p['torque']['wait_for'] == 'simulator,energy_monitor'  # nothing recorded is lost
    assert p['simulator']['wait_for'] == 'energy_monitor'
    assert p['gait']['wait_for'] == 'simulator,torque,energy_monitor'
    quiet, _ = params(bag_path='', summary_path='')
    assert quiet['simulator']['wait_for'] == '' and 'summary_path' not in quiet['energy_monitor']
    assert quiet['gait']['wait_for'] == 'simulator,torque'


def test_the_run_is_bounded() -> None:
    assert run_steps(2.1, 5.0, 0.01) == pytest.approx(263.89, rel=1e-4)
    check_run(2.1, 5.0, 0.01)
    for periods in (0.0, -1.0, math.nan, math.inf, 1e308):
        with pytest.raises(ParameterError, match="parameter 'periods' must be in"):
            check_run(periods, 5.0, 0.01)
    p_max = MAX_STEPS * 0.01 * 5.0 / (2 * math.pi)
    check_run(p_max * 0.999, 5.0, 0.01)
    with pytest.raises(ParameterError, match='at most 1,000,000 control steps'):
        check_run(p_max * 1.001, 5.0, 0.01)


@pytest.mark.parametrize('kw, name', [
    (dict(alpha=9.0), 'alpha'), (dict(omega=1e308), 'omega'), (dict(T=1e308), 'T'),
    (dict(links=3), 'links'), (dict(c_xo=1e308), 'c_xo'), (dict(c_yo=-1.0), 'c_yo'),
    (dict(control_period=0.0), 'control_period'), (dict(gait='crawl'), 'gait'),
    (dict(mode='fast'), 'mode'), (dict(periods=0.0), 'periods'),
])
def test_every_value_is_checked_against_the_node_tables(kw, name) -> None:
    p, periods = params(**kw)
    with pytest.raises(ParameterError, match=f"parameter '{name}'"):
        check_graph_params(p, periods)


def test_python_scripts_run_under_this_interpreter(tmp_path) -> None:
    script = tmp_path / 'with space' / 'node'
    script.parent.mkdir()
    script.write_text('#!/some path/with spaces/python\nprint(1)\n')
    assert command(script) == [sys.executable, str(script)]
    other = tmp_path / 'tool'
    other.write_text('#!/bin/sh\necho 1\n')
    assert command(other) == [str(other)]


def test_children_die_with_their_parent_even_on_sigkill(tmp_path) -> None:
    """A parent starts a child through processes.start, then is SIGKILLed: the child goes."""
    pid_file = tmp_path / 'child.pid'
    code = (f'import subprocess, sys, time\n'
            f'from snake_bringup.processes import start\n'
            f'p = start(["sleep", "300"], None, subprocess.DEVNULL)\n'
            f'open({str(pid_file)!r}, "w").write(str(p.pid))\n'
            f'time.sleep(300)\n')
    parent = subprocess.Popen([sys.executable, '-c', code], env=dict(os.environ))
    deadline = time.monotonic() + 60
    while not pid_file.exists() or not pid_file.read_text():
        assert parent.poll() is None, f'the parent exited {parent.returncode}'
        assert time.monotonic() < deadline, 'no child after 60 s'
        time.sleep(0.05)
    child = int(pid_file.read_text())
    assert os.getpgid(child) == child  # a process group of its own
    parent.send_signal(signal.SIGKILL)
    parent.wait(10)
    deadline = time.monotonic() + 30
    while _alive(child):
        assert time.monotonic() < deadline, f'child {child} outlived its SIGKILLed parent'
        time.sleep(0.05)


def _alive(pid: int) -> bool:
    try:
        with open(f'/proc/{pid}/stat') as f:
            return f.read().split()[2] != 'Z'
    except FileNotFoundError:
        return False
