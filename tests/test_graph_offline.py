"""The lockstep graph against the offline engine (simulate) for the three gaits."""

from __future__ import annotations

import math
from pathlib import Path

import pytest
from _graph_tools import CHECK, needs_graph

pytestmark = [needs_graph, pytest.mark.ros, pytest.mark.integration]

TOL = 5e-3  # relative
OTHER_CASES = {  # env b and env h
    'lateral_undulation': dict(gait='lateral_undulation', alpha=0.5, omega=0.5,
                               c_xo=0.1, c_yo=0.3),
    'sinus_lifting': dict(gait='sinus_lifting', alpha=0.7, omega=2.0, c_xo=0.1, c_yo=1.0),
}


def _compare(s: dict, case: dict) -> dict:
    from snake_model.engine.simulation import Case, simulate
    ref = simulate(Case(**case)).summary()
    assert s['complete'] and s['fallback_steps'] == 0
    assert abs(s['t_end'] - ref['t_end']) < 1e-9
    for key in ('speed', 'efficiency'):
        assert abs(s[key] / ref[key] - 1) < TOL, (key, s[key], ref[key])
    return ref


RECORDED = {'speed': 0.1322, 'efficiency': 0.05996}  # README's figures of the check case:
# a regression anchor taken from the offline engine, not an independent truth (the paper
# gives no figure for this case)


@pytest.mark.timeout(400)
def test_check_case_matches_offline_and_the_bag(check_run) -> None:
    """Graph vs the offline engine (another stepping loop), and the summary's speed vs the
    CM positions the simulator published (read from the bag, not from the monitor)."""
    s = check_run['summary']
    ref = _compare(s, CHECK)
    odom = check_run['msgs']['/sim/cm_odom']
    first, last = odom[0].pose.pose.position, odom[-1].pose.pose.position
    t_last = odom[-1].header.stamp.sec + 1e-9 * odom[-1].header.stamp.nanosec
    assert abs(t_last - s['t_end']) < 1e-6
    distance = math.hypot(last.x - first.x, last.y - first.y)
    assert distance > 0.1, 'the robot did not move'
    assert abs(s['speed'] - distance / s['t_end']) < 1e-9 * s['speed']
    assert abs(s['efficiency'] - distance / s['E_total']) < 1e-9 * s['efficiency']
    assert abs(ref['speed'] - RECORDED['speed']) < 1e-4
    assert abs(ref['efficiency'] - RECORDED['efficiency']) < 1e-5


@pytest.mark.slow
@pytest.mark.timeout(500)
@pytest.mark.parametrize('name', sorted(OTHER_CASES))
def test_other_gaits_match_offline(name: str, tmp_path: Path, domain: int) -> None:
    from snake_bringup.launcher import run_graph
    case = OTHER_CASES[name]
    s = run_graph(**case, run_dir=tmp_path / 'run', domain_id=domain, timeout=450)
    ref = _compare(s, case)
    if name == 'lateral_undulation':  # every link grounded: no weight to lift, no pitch work
        assert s['E_pitch'] <= 1e-12 and ref['E_pitch'] <= 1e-12
    else:
        assert s['E_pitch'] > 0
