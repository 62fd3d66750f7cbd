"""A lifting pattern of the family on the four-node graph.

1. The best pattern found for environment (f) (config/best_pattern_f.yaml) through the lockstep
   graph, recorded to a bag: speed and efficiency within 0.5 % of the offline engine, every
   recorded mask the pattern's, the pattern in the bag's run settings and in analyze's report.
2. The rule changed on the live gait node: bad values refused with a reason (nothing changes),
   then the pinned pattern set at run time, from one step on, whole.
"""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from _graph_tools import (
    ManualGraph,
    Probe,
    endless_params,
    expected_mask,
    needs_graph,
    read_bag,
    wait_until,
)

pytestmark = [needs_graph, pytest.mark.ros, pytest.mark.integration]

TOL = 5e-3  # relative: the 0.5 %
N = 16
RULE = ('gait', 'k_phi', 'lift_phase', 'lift_windows')


def pinned() -> dict:
    from snake_bringup.run_graph import read_settings
    return read_settings('best_pattern_f.yaml')


def offline(s: dict) -> dict:
    from snake_model.engine.case import PatternCase
    from snake_model.engine.simulation import simulate
    from snake_model.physics.environments import ENVIRONMENTS
    c_xo, c_yo = ENVIRONMENTS[s['env']]
    return simulate(PatternCase(s['gait'], s['alpha'], s['omega'], c_xo, c_yo, k_phi=s['k_phi'],
                                phase=s['lift_phase'], windows=s['lift_windows'])).summary()


def by_step(msgs: list) -> dict[int, object]:
    """YawTargets (each with its step's mask) by step."""
    return {int(m.step): m for m in msgs}


@pytest.mark.timeout(300)
def test_best_f_pattern_through_the_graph_matches_offline_and_is_recorded(tmp_path: Path,
                                                                          domain: int) -> None:
    from snake_bringup.launcher import RunSettings, run_graph
    from snake_model.gait.rules import serpenoid_mask
    from snake_model.physics.environments import ENVIRONMENTS
    p = pinned()
    c_xo, c_yo = ENVIRONMENTS[p['env']]
    settings = RunSettings(p['gait'], p['alpha'], p['omega'], c_xo, c_yo, k_phi=p['k_phi'],
                           lift_phase=p['lift_phase'], lift_windows=p['lift_windows'])
    s = run_graph(settings, run_dir=tmp_path / 'run', domain_id=domain, timeout=250)
    ref = offline(p)
    assert s['complete'] and s['clean'] and s['fallback_steps'] == 0
    assert abs(s['t_end'] - ref['t_end']) < 1e-9
    for key in ('speed', 'efficiency'):
        assert abs(s[key] / ref[key] - 1) < TOL, (key, s[key], ref[key])
    assert ref['E_pitch'] > 0 and s['E_pitch'] > 0
    assert {k: s[k] for k in RULE} == {k: p[k] for k in RULE} and s['pattern'] == 'family'
    assert 'changes' not in s

    # the bag: its run settings name the pattern; every mask is the pattern's
    msgs, _ = read_bag(s['bag'])
    yts, masks = by_step(msgs['/gait/yaw_targets']), by_step(msgs['/gait/yaw_targets'])
    assert sorted(yts) == sorted(masks) == list(range(s['steps'] + 1))
    for k, yt in yts.items():
        assert (yt.gait, yt.k_phi, yt.lift_phase, yt.lift_windows) == tuple(p[r] for r in RULE)
        assert np.array_equal(np.asarray(masks[k].grounded, bool), expected_mask(yt)), k
    paper = sum(not np.array_equal(np.asarray(masks[k].grounded, bool), serpenoid_mask(
        yt.phase + 0.5 * yt.omega * yt.dt, yt.alpha, 2.0, N, yt.gait, 0.92, 'serpenoid'))
        for k, yt in yts.items())
    assert paper > 10, 'the masks are those of the paper\'s sinus-lifting criterion'

    from snake_bags.bag_analysis import read_run
    run = read_run(s['bag'])
    assert {k: run.settings[k] for k in RULE} == {k: p[k] for k in RULE}
    assert run.settings['pattern'] == 'family' and run.complete
    out = subprocess.run([sys.executable, '-m', 'snake_study.cli.analyze', s['bag'],
                          '--json'], capture_output=True, text=True, timeout=120,
                         stdin=subprocess.DEVNULL)
    assert out.returncode == 0, out.stderr
    row = json.loads(out.stdout)
    assert {k: row[k] for k in RULE} == {k: p[k] for k in RULE} and row['pattern'] == 'family'
    assert abs(row['speed'] / s['speed'] - 1) < 1e-9
    print("\ngraph vs offline, best (f) pattern: " + ', '.join(
        f"{k} {s[k]:.6g} / {ref[k]:.6g} ({100 * (s[k] / ref[k] - 1):+.3f} %)"
        for k in ('speed', 'efficiency', 'E_yaw', 'E_pitch'))
        + f"; wall {s['wall_time']:.2f} s")


def _latest(probe: Probe) -> int:
    nfs = probe.get('/sim/normal_forces')
    return int(nfs[-1].step) if nfs else -1


@pytest.mark.timeout(400)
def test_the_pattern_changes_on_the_live_gait_node(tmp_path: Path, domain: int) -> None:
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from snake_model.gait.rules import serpenoid_mask
    from snake_msgs.msg import NormalForces

    p = pinned()
    run_dir = tmp_path / 'run'
    graph = ManualGraph(run_dir, domain, endless_params(run_dir, alpha=p['alpha'],
                                                        omega=p['omega']))
    probe = Probe(domain)
    got: dict = {}
    try:
        probe.subscribe('/sim/normal_forces', NormalForces,
                        QoSProfile(depth=10000, reliability=ReliabilityPolicy.RELIABLE))
        graph.start_all()

        def at(k: int) -> None:
            def cond():
                if graph.dead():
                    raise RuntimeError(f'{graph.dead()} exited\n{graph.tails()}')
                return _latest(probe) >= k
            wait_until(cond, 180.0, f'/sim/normal_forces step {k}')

        at(20)
        got['bad'] = probe.set_parameters('gait', {'lift_windows': 9,
                                                    'lift_phase': 2.0 * math.pi})
        got['after_bad'] = probe.get_parameters('gait', ['lift_windows', 'lift_phase'])
        at(_latest(probe) + 20)
        got['set'] = probe.set_parameters('gait', {k: p[k] for k in RULE})
        at(_latest(probe) + 100)
    finally:
        nfs = probe.get('/sim/normal_forces')
        probe.close()
        graph.stop()
    bad_windows, bad_phase = got['bad']
    # out of the descriptor's closed range: rclpy's reason; the open end: the table's check
    assert not bad_windows.successful and 'lift_windows' in bad_windows.reason \
        and 'Min: 1, Max: 4' in bad_windows.reason, bad_windows.reason
    assert not bad_phase.successful and "'lift_phase'" in bad_phase.reason \
        and '[0, 6.28319)' in bad_phase.reason, bad_phase.reason
    assert got['after_bad'] == [1, 0.0]
    assert all(r.successful for r in got['set']), [r.reason for r in got['set']]

    msgs, _ = read_bag(run_dir / 'bag')
    yts, masks = by_step(msgs['/gait/yaw_targets']), by_step(msgs['/gait/yaw_targets'])
    steps = sorted(k for k in yts if k in masks)
    rule = {k: tuple(getattr(yts[k], r) for r in RULE) for k in steps}
    new = tuple(p[r] for r in RULE)
    k_set = min(k for k in steps if rule[k] == new)
    assert 20 < k_set and all(rule[k] == (new if k >= k_set else ('sidewinding', 1.0, 0.0, 1))
                              for k in steps), 'the rule changed other than at one step'
    assert max(steps) >= k_set + 80
    wrong = [k for k in steps if not np.array_equal(np.asarray(masks[k].grounded, bool),
                                                    expected_mask(yts[k]))]
    assert not wrong, f'masks differ from their step\'s rule at {wrong[:10]}'
    old_rule = sum(not np.array_equal(np.asarray(masks[k].grounded, bool), serpenoid_mask(
        yts[k].phase + 0.5 * yts[k].omega * yts[k].dt, p['alpha'], 2.0, N, 'sidewinding', 1.0,
        'serpenoid')) for k in steps if k >= k_set)
    assert old_rule > 10, 'the masks did not change with the rule'
    assert not any(m.fallback for m in nfs if int(m.step) >= k_set)
    summary = json.loads((run_dir / 'summary.json').read_text())
    assert summary['pattern'] == 'paper' and summary['gait'] == 'sidewinding'
    (change,) = summary['changes']
    assert change['step'] == k_set and change['pattern'] == 'family'
    assert {k: change[k] for k in RULE} == {k: p[k] for k in RULE}
    assert math.isclose(yts[k_set].phase, yts[k_set - 1].phase + p['omega'] * yts[k_set - 1].dt,
                        rel_tol=0, abs_tol=1e-9)
