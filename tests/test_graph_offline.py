"""The lockstep graph against the offline engine (simulate) for the three gaits."""

from __future__ import annotations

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
    from snake_gait_controller.simulation import Case, simulate
    ref = simulate(Case(**case)).summary()
    assert s['complete'] and s['fallback_steps'] == 0
    assert abs(s['t_end'] - ref['t_end']) < 1e-9
    for key in ('speed', 'efficiency'):
        assert abs(s[key] / ref[key] - 1) < TOL, (key, s[key], ref[key])
    return ref


@pytest.mark.timeout(400)
def test_check_case_speed_and_efficiency(check_run) -> None:
    ref = _compare(check_run['summary'], CHECK)
    assert abs(ref['speed'] - 0.1322) < 1e-4 and abs(ref['efficiency'] - 0.05996) < 1e-5


@pytest.mark.slow
@pytest.mark.timeout(500)
@pytest.mark.parametrize('name', sorted(OTHER_CASES))
def test_other_gaits_match_offline(name: str, tmp_path: Path, domain: int) -> None:
    from snake_gait_controller.launcher import run_graph
    case = OTHER_CASES[name]
    s = run_graph(**case, run_dir=tmp_path / 'run', domain_id=domain, timeout=450)
    ref = _compare(s, case)
    if name == 'lateral_undulation':  # every link grounded: no weight to lift, no pitch work
        assert s['E_pitch'] <= 1e-12 and ref['E_pitch'] <= 1e-12
    else:
        assert s['E_pitch'] > 0
