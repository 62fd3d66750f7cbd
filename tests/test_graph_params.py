"""Bad parameter values at start-up: exit code 2 and one line naming the parameter and its
allowed range."""

from __future__ import annotations

import subprocess

import pytest
from _graph_tools import needs_graph

pytestmark = [needs_graph, pytest.mark.ros]

BAD = [  # node, override, parameter, allowed range as printed
    ('gait', 'alpha:=9.0', 'alpha', '(0, 2)'),  # links/(4T) = 16/(4*2)
    ('gait', 'omega:=0.0', 'omega', '[0.001, 1000]'),
    ('gait', 'lift_phase:=6.3', 'lift_phase', '[0, 6.28319)'),
    ('simulator', 'c_yo:=-1.0', 'c_yo', '(0, 100]'),
    ('simulator', 'env:=z', 'env', "'h'"),
    ('torque', 'links:=2', 'links', '[4, 64]'),
]


@pytest.mark.timeout(120)
@pytest.mark.parametrize('node,override,name,allowed', BAD,
                         ids=[f'{n}-{o}' for n, o, _, _ in BAD])
def test_bad_start_parameter_exit_2(node: str, override: str, name: str, allowed: str,
                                    domain: int) -> None:
    from _graph_tools import PACKAGES, graph_env
    from snake_bringup.launcher import find_executable
    exe = find_executable(PACKAGES[node], node)
    p = subprocess.run([str(exe), '--ros-args', '-p', override], env=graph_env(domain),
                       capture_output=True, text=True, timeout=90, stdin=subprocess.DEVNULL)
    assert p.returncode == 2, (p.returncode, p.stdout[-2000:], p.stderr[-2000:])
    lines = [ln for ln in p.stderr.splitlines() if f"'{name}'" in ln or f' {name} ' in ln]
    assert lines, f'no stderr line names {name}: {p.stderr[-2000:]}'
    assert any(allowed in ln for ln in lines), (allowed, lines)
    assert 'Traceback' not in p.stderr, p.stderr[-2000:]
