"""Shared fixtures of the topic-level tests: a private ROS_DOMAIN_ID per graph, the check case
run once per session, skips when rclpy or the built workspace are missing."""

from __future__ import annotations

import os
from pathlib import Path

import pytest
from _graph_tools import CHECK, workspace_built

# Test graphs stay on this machine (each also gets its own ROS_DOMAIN_ID).
os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
os.environ.pop('ROS_LOCALHOST_ONLY', None)


@pytest.fixture
def domain() -> int:
    """A ROS_DOMAIN_ID of its own for one test's graph."""
    from _graph_tools import reserve_domain

    with reserve_domain() as d:
        yield d


@pytest.fixture(scope='session')
def check_run(tmp_path_factory) -> dict:
    """The check case (sidewinding, alpha 1.0, omega 5, env f) once through the lockstep graph,
    with the bag read back: {'summary': ..., 'msgs': {topic: [...]}, 'counts': {...}}."""
    if not workspace_built():
        pytest.skip('workspace not built')
    from _graph_tools import read_bag, reserve_domain
    from snake_bringup.launcher import run_graph
    run_dir = Path(tmp_path_factory.mktemp('check')) / 'run'
    with reserve_domain() as d:
        s = run_graph(**CHECK, run_dir=run_dir, domain_id=d, timeout=300)
    msgs, counts = read_bag(s['bag'])
    return {'summary': s, 'msgs': msgs, 'counts': counts}
