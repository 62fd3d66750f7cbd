"""Rates and stamps of a lockstep run: one sim time per control step on every per-step topic,
/sim/base_odom every base_odom_period (and at the end), /clock at every integration sub-step,
stamps strictly increasing."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from _graph_tools import CHECK, decimated_stamps, needs_graph, sim_param_default, stamp_ns

pytestmark = [needs_graph, pytest.mark.ros, pytest.mark.integration]

STEPPED = ('/gait/yaw_targets', '/torque/pitch_torques',
           '/sim/normal_forces', '/energy/state')
UNSTEPPED = ('/sim/joint_states',)
VIEWS = ('/sim/cm_odom', '/joint_states')  # at view_rate, t_0 and the closing state included
DECIMATED = '/sim/base_odom'  # every base_odom_period sim seconds (default 0.05 s), and at t_N
CONTROL_PERIOD = 0.01


def _step_stamps(msgs: dict) -> list[int]:
    """Stamps t_k (ns) of YawTargets 0..N, checked against their exact time field."""
    yts = msgs['/gait/yaw_targets']
    by_step = {int(m.step): m for m in yts}
    assert len(by_step) == len(yts), 'a YawTargets step published twice'
    n_steps = max(by_step)
    assert sorted(by_step) == list(range(n_steps + 1))
    out = []
    for k in range(n_steps + 1):
        m = by_step[k]
        assert stamp_ns(m.header.stamp) == round(m.time * 1e9), (k, m.time)
        out.append(stamp_ns(m.header.stamp))
    return out


def _clock_ticks(msgs: dict) -> np.ndarray:
    return np.array([stamp_ns(m.clock) for m in msgs['/clock']], dtype=np.int64)


@pytest.mark.timeout(400)
def test_every_topic_of_step_k_has_the_same_stamp(check_run) -> None:
    msgs = check_run['msgs']
    stamps = _step_stamps(msgs)
    n_steps = len(stamps) - 1
    assert n_steps == check_run['summary']['steps'] == 264
    for topic in STEPPED:
        by_step: dict[int, int] = {}
        for m in msgs[topic]:
            assert int(m.step) not in by_step, (topic, 'step twice', m.step)
            by_step[int(m.step)] = stamp_ns(m.header.stamp)
        assert sorted(by_step) == list(range(n_steps + 1)), topic
        bad = [k for k in by_step if by_step[k] != stamps[k]]
        assert not bad, f'{topic}: steps {bad[:5]} carry another stamp than YawTargets'
    for topic in UNSTEPPED:  # one message per step, at t_k, in step order
        got = [stamp_ns(m.header.stamp) for m in msgs[topic]]
        assert got == stamps, topic
    views = decimated_stamps(stamps, 1.0 / sim_param_default('view_rate'))
    assert views[0] == stamps[0] and views[-1] == stamps[-1] and len(views) < len(stamps)
    for topic in VIEWS:
        assert [stamp_ns(m.header.stamp) for m in msgs[topic]] == views, topic
    assert [stamp_ns(m.transforms[0].header.stamp) for m in msgs['/tf']] == views
    expected = decimated_stamps(stamps, sim_param_default('base_odom_period'))
    assert [stamp_ns(m.header.stamp) for m in msgs[DECIMATED]] == expected
    assert expected[0] == stamps[0] and expected[-1] == stamps[-1] and len(expected) == 54


@pytest.mark.timeout(400)
def test_step_times_dt_and_phase_are_consistent(check_run) -> None:
    yts = sorted(check_run['msgs']['/gait/yaw_targets'], key=lambda m: int(m.step))
    duration = 2.1 * 2 * math.pi / CHECK['omega']
    for a, b in zip(yts, yts[1:], strict=False):
        assert not a.last
        assert math.isclose(b.time - a.time, a.dt, rel_tol=0, abs_tol=1e-12), a.step
        assert 0 < a.dt <= CONTROL_PERIOD + 1e-12
        assert math.isclose(b.phase, a.phase + a.omega * a.dt, rel_tol=0, abs_tol=1e-12)
    for m in yts[:-1]:
        assert math.isclose(m.time, m.step * CONTROL_PERIOD, rel_tol=0, abs_tol=1e-12)
    assert yts[-1].last and yts[-1].dt == 0.0
    assert math.isclose(yts[-1].time, duration, rel_tol=0, abs_tol=1e-12)
    assert yts[0].time == 0.0 and yts[0].phase == 0.0


@pytest.mark.timeout(400)
def test_stamps_strictly_increasing_per_topic(check_run) -> None:
    msgs = check_run['msgs']
    for topic in (*STEPPED, *UNSTEPPED, DECIMATED):
        ns = np.array([stamp_ns(m.header.stamp) for m in msgs[topic]])
        assert np.all(np.diff(ns) > 0), f'{topic}: stamps not strictly increasing in bag order'
    ticks = _clock_ticks(msgs)
    assert ticks.size and np.all(np.diff(ticks) > 0), '/clock not strictly increasing'
    markers = [stamp_ns(m.markers[0].header.stamp) for m in msgs['/sim/markers']]
    assert markers and np.all(np.diff(markers) > 0), '/sim/markers not strictly increasing'


def _check_clock_grid(ticks: np.ndarray, stamps: list[int], h_max: float) -> list[int]:
    """Every t_k on /clock; between t_k and t_{k+1} equally spaced ticks no farther apart than
    h_max; nothing after t_N. Returns the ticks per step."""
    assert ticks[0] == stamps[0] == 0
    assert ticks[-1] == stamps[-1], 'the last /clock is not the closing time t_N'
    missing = sorted(set(stamps) - set(ticks.tolist()))
    assert not missing, f'step times missing on /clock: {missing[:5]}'
    per_step = []
    for k in range(len(stamps) - 1):
        lo, hi = stamps[k], stamps[k + 1]
        inside = ticks[(ticks >= lo) & (ticks < hi)]
        gaps = np.diff(np.append(inside, hi))
        assert np.all(np.abs(gaps - (hi - lo) / inside.size) <= 1.0), (
            f'step {k}: /clock ticks not at equal sub-steps: {inside.tolist()}')
        assert gaps.max() <= round(h_max * 1e9) + 1, (
            f'step {k}: /clock advances by {gaps.max()} ns > integration_step {h_max} s')
        per_step.append(int(inside.size))
    return per_step


@pytest.mark.timeout(400)
def test_clock_advances_by_the_integration_step(check_run) -> None:
    """Default parameters: /clock ticks at every RK4 sub-step (<= integration_step apart)."""
    msgs = check_run['msgs']
    _check_clock_grid(_clock_ticks(msgs), _step_stamps(msgs), sim_param_default('integration_step'))


@pytest.mark.timeout(400)
def test_clock_ticks_every_substep(tmp_path: Path, domain: int) -> None:
    """integration_step = control_period / 4: four /clock ticks per control step, 2.5 ms apart
    (the shortened last step gets ceil(dt/h) ticks)."""
    from _graph_tools import read_bag
    from snake_bringup.launcher import run_graph
    h = CONTROL_PERIOD / 4
    s = run_graph(**CHECK, periods=0.25, run_dir=tmp_path / 'run', domain_id=domain,
                  timeout=300, extra_params={'simulator': {'integration_step': h}})
    assert s['complete']
    msgs, _ = read_bag(s['bag'])
    stamps = _step_stamps(msgs)
    ticks = _clock_ticks(msgs)
    per_step = _check_clock_grid(ticks, stamps, h)
    want = [math.ceil((b - a) * 1e-9 / h - 1e-9) for a, b in zip(stamps, stamps[1:],
                                                                 strict=False)]
    assert per_step == want
    assert ticks.size == sum(want) + 1
