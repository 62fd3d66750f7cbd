"""Lockstep runs are deterministic: a second run, and a run on a loaded machine, give the same
summary numbers bit for bit."""

from __future__ import annotations

from pathlib import Path

import pytest
from _graph_tools import CHECK, needs_graph

pytestmark = [needs_graph, pytest.mark.ros, pytest.mark.integration]

NUMBERS = ('t_end', 'steps', 'speed', 'efficiency', 'E_total', 'E_yaw', 'E_pitch',
           'E_pitch_ratio', 'distance', 'cm_start', 'cm_end', 'e_yaw', 'e_pitch',
           'fallback_steps', 'complete')


def _numbers(s: dict) -> dict:
    return {k: s[k] for k in NUMBERS}


def _diff(a: dict, b: dict) -> list[str]:
    return [f'{k}: {a[k]!r} != {b[k]!r}' for k in NUMBERS if a[k] != b[k]]


@pytest.mark.timeout(400)
def test_two_runs_identical(check_run, tmp_path: Path, domain: int) -> None:
    from snake_bringup.launcher import run_graph
    s = run_graph(**CHECK, run_dir=tmp_path / 'run', domain_id=domain, timeout=300)
    assert not _diff(_numbers(check_run['summary']), _numbers(s))


@pytest.mark.slow
@pytest.mark.timeout(600)
def test_loaded_machine_same_results(check_run, tmp_path: Path, domain: int) -> None:
    from _graph_tools import cpu_burners
    from snake_bringup.launcher import run_graph
    with cpu_burners(2):
        s = run_graph(**CHECK, run_dir=tmp_path / 'run', domain_id=domain, timeout=540)
    assert not _diff(_numbers(check_run['summary']), _numbers(s))
