"""The gait node's lifting patterns without ROS: its parameter table, the generator's masks under
a pattern (the family's, step by step), run-time changes of the rule at a step boundary, the
run's parameters and the launcher's command line, the monitor's labels, the pinned (f) pattern."""

import dataclasses
import math

import numpy as np
import pytest
from snake_bringup import run_graph as run_graph_cli
from snake_bringup.graph_params import check_graph_params, graph_params
from snake_gait_controller.gait_params import check_gait_values, gait_params
from snake_gait_controller.run_monitor import GaitSegment, RunMonitor
from snake_model.engine.case import PatternCase
from snake_model.gait import lifting_patterns
from snake_model.gait.gait_generator import GaitGenerator
from snake_model.gait.lifting_patterns import LiftingPattern, feasibility
from snake_model.gait.rules import serpenoid_mask
from snake_ros_common.parameters import ParameterError

N, DT = 16, 0.01
TWO_PI = 2 * math.pi
PATTERNS = [  # (gait, k_phi, lift_phase, lift_windows)
    ('sinus_lifting', 0.8249778530072209, 3.247939522774049, 1),  # the pinned (f) pattern
    ('sidewinding', 0.9, 1.0, 1),
    ('sinus_lifting', 0.85, 0.4, 2),
    ('sidewinding', 1.0, 5.5, 3),
]


def table() -> dict:
    return {p.name: p for p in gait_params()}


def values(**kw) -> dict:
    v = {p.name: p.default for p in gait_params()}
    v.update(kw)
    return v


def midpoint_phase(s, omega: float) -> float:
    return s.psi + 0.5 * omega * s.dt


# ------------------------------------------------------------------ the parameter table


def test_the_table_holds_the_family_with_the_papers_rule_as_default() -> None:
    t = table()
    assert t['lift_phase'].default == 0.0 and t['lift_windows'].default == 1
    assert t['k_phi'].default == 0.0  # <= 0: the gait's own threshold
    assert (t['lift_phase'].lo, t['lift_phase'].hi, t['lift_phase'].hi_open) == (0.0, TWO_PI,
                                                                                  True)
    assert (t['lift_windows'].lo, t['lift_windows'].hi) == (1, lifting_patterns.MAX_WINDOWS)
    g = GaitGenerator.from_params(values())
    assert g.rule.is_paper and g.k_phi == 1.0  # sidewinding, the paper's criterion


@pytest.mark.parametrize('name, value, allowed', [
    ('lift_phase', -0.1, '[0, 6.28319)'), ('lift_phase', TWO_PI, '[0, 6.28319)'),
    ('lift_phase', math.nan, '[0, 6.28319)'), ('lift_phase', math.inf, '[0, 6.28319)'),
    ('lift_phase', 'x', 'float'), ('lift_windows', 0, '[1, 4]'), ('lift_windows', 5, '[1, 4]'),
    ('lift_windows', 1.5, 'int'), ('lift_windows', True, 'int'),
])
def test_bad_values_are_refused_naming_the_parameter_and_range(name, value, allowed) -> None:
    with pytest.raises(ParameterError, match=f"parameter '{name}' must be") as exc:
        table()[name].check(value)
    assert allowed in str(exc.value) and '\n' not in str(exc.value)


@pytest.mark.parametrize('gait', ['sidewinding', 'sinus_lifting'])
@pytest.mark.parametrize('k_phi', [-1.0, 0.0, 1e-9, 0.5, 1.0])
@pytest.mark.parametrize('phase', [0.0, 1e-12, math.pi, math.nextafter(TWO_PI, 0.0)])
@pytest.mark.parametrize('windows', [1, 2, lifting_patterns.MAX_WINDOWS])
def test_every_value_the_table_takes_is_a_member_of_the_family(gait, k_phi, phase,
                                                                windows) -> None:
    v = values(gait=gait, k_phi=k_phi, lift_phase=phase, lift_windows=windows)
    for p in gait_params():
        p.check(v[p.name])
    g = GaitGenerator.from_params(v)
    try:
        check_gait_values(v)
    except ParameterError as exc:  # a rule that grounds no link is refused
        assert '\n' not in str(exc)
        if 0 < k_phi < 1e-3:  # spec.RANGES['k_phi'], as offline
            assert "parameter 'k_phi' must be in [0.001, 1]" in str(exc)
            return
        assert 'grounds no link' in str(exc)
        assert not any(g.next().grounded.any() for _ in range(200))
        return
    assert g.next().grounded.shape == (N,)
    if (phase, windows) != (0.0, 1):
        assert g.rule == LiftingPattern(g.k_phi, gait == 'sidewinding', phase, windows)


# ------------------------------------------------------------------ masks under a pattern


@pytest.mark.parametrize('gait, k_phi, phase, windows', PATTERNS)
def test_generator_masks_are_the_familys_at_every_step_midpoint(gait, k_phi, phase,
                                                                 windows) -> None:
    alpha, omega = 0.9, 8.0
    g = GaitGenerator(gait, alpha, omega, 2.0, N, DT, k_phi, lift_phase=phase,
                      lift_windows=windows)
    pattern = LiftingPattern(k_phi, gait == 'sidewinding', phase, windows)
    paper_differs = 0
    for _ in range(200):  # over two periods
        s = g.next()
        psi = midpoint_phase(s, omega)
        assert np.array_equal(s.grounded, pattern.mask(psi, alpha, 2.0, N, 'serpenoid')), s.step
        assert (s.lift_phase, s.lift_windows, s.k_phi) == (phase, windows, k_phi)
        paper = serpenoid_mask(psi, alpha, 2.0, N, gait, k_phi, 'serpenoid')
        paper_differs += not np.array_equal(s.grounded, paper)
        if windows == 1:  # one window: the serpenoid's rule at the phase shifted by delta
            shifted = serpenoid_mask(psi + phase, alpha, 2.0, N, gait, k_phi, 'serpenoid')
            assert np.array_equal(s.grounded, shifted), s.step
    assert paper_differs > 10  # the pattern is not the paper's rule under another name


def test_a_rule_change_holds_from_the_next_unpublished_step_whole() -> None:
    alpha, omega = 1.0, 5.0
    g = GaitGenerator.from_params(values(alpha=alpha, omega=omega))
    before = [g.next() for _ in range(30)]
    g.update(values(alpha=alpha, omega=omega, gait='sinus_lifting', k_phi=0.8, lift_phase=2.0,
                    lift_windows=2))
    after = [g.next() for _ in range(60)]
    pattern = LiftingPattern(0.8, False, 2.0, 2)
    for s in before:
        want = serpenoid_mask(midpoint_phase(s, omega), alpha, 2.0, N, 'sidewinding', 1.0,
                              'serpenoid')
        assert np.array_equal(s.grounded, want) and s.lift_windows == 1
    for s in after:  # the first step after the change already follows the new rule
        want = pattern.mask(midpoint_phase(s, omega), alpha, 2.0, N, 'serpenoid')
        assert np.array_equal(s.grounded, want) and (s.gait, s.lift_windows) == (
            'sinus_lifting', 2)
    assert after[0].psi == pytest.approx(before[-1].psi + omega * DT)  # no jump in phase
    g.update(values(alpha=alpha, omega=omega))  # back to the paper's rule
    assert g.rule.follows_curvature and g.next().lift_phase == 0.0


def test_during_a_blend_the_pattern_reads_the_blended_lifting_wave() -> None:
    """alpha alone blended: w and the threshold both scale with the amplitude, so the masks
    are the pattern's (which do not depend on alpha); a T blend starts on the old shape's masks
    and ends on the new one's."""
    omega, pattern = 5.0, LiftingPattern(0.85, False, 0.4, 2)
    g = GaitGenerator('sinus_lifting', 1.0, omega, 2.0, N, DT, 0.85, lift_phase=0.4,
                      lift_windows=2, ramp_time=0.5)
    for _ in range(10):
        g.next()
    g.set_shape(0.6, 2.0)
    for _ in range(50):
        s = g.next()
        want = pattern.mask(midpoint_phase(s, omega), 0.6, 2.0, N, 'serpenoid')
        assert np.array_equal(s.grounded, want), s.step
    g.ramp_time = 1.0
    g.set_shape(0.6, 1.5)
    first = g.next()  # midpoint w = 0.5 dt / 1 s into the blend: almost the old shape
    psi = midpoint_phase(first, omega)
    assert np.array_equal(first.grounded, pattern.mask(psi, 0.6, 2.0, N, 'serpenoid'))
    for _ in range(120):
        s = g.next()
    psi = midpoint_phase(s, omega)
    assert np.array_equal(s.grounded, pattern.mask(psi, 0.6, 1.5, N, 'serpenoid'))


def test_lateral_undulation_grounds_every_link_whatever_the_pattern() -> None:
    g = GaitGenerator('lateral_undulation', 1.0, 5.0, 2.0, N, DT, 0.5, lift_phase=1.0,
                      lift_windows=3)
    assert not g.rule.lifts_any(2.0, N, 'serpenoid')
    assert all(g.next().grounded.all() for _ in range(50))


# ------------------------------------------------------------------ the run's parameters


def run_params(**kw) -> dict:
    a = dict(gait='sinus_lifting', alpha=0.9, omega=8.0, c_xo=0.1, c_yo=0.5, T=2.0, links=N,
             periods=2.1, control_period=DT, mode='lockstep', bag_path='b', summary_path='s',
             storage='mcap')
    a.update(kw)
    return graph_params(**a)


def test_graph_params_pass_the_pattern_to_the_gait_node_only() -> None:
    p = run_params(k_phi=0.8, lift_phase=3.0, lift_windows=2)
    assert {k: p['gait'][k] for k in ('k_phi', 'lift_phase', 'lift_windows')} == {
        'k_phi': 0.8, 'lift_phase': 3.0, 'lift_windows': 2}
    assert isinstance(p['gait']['lift_windows'], int)
    assert not any('lift_phase' in p[n] for n in ('simulator', 'torque', 'energy_monitor'))
    check_graph_params(p, 2.1)
    q = run_params()
    assert (q['gait']['k_phi'], q['gait']['lift_phase'], q['gait']['lift_windows']) == (0.0,
                                                                                        0.0, 1)


@pytest.mark.parametrize('kw, name', [
    (dict(lift_phase=7.0), 'lift_phase'), (dict(lift_phase=-1.0), 'lift_phase'),
    (dict(lift_windows=0), 'lift_windows'), (dict(lift_windows=2.5), 'lift_windows'),
    (dict(lift_windows='two'), 'lift_windows'), (dict(k_phi=1.5), 'k_phi'),
])
def test_bad_patterns_are_refused_before_anything_starts(kw, name) -> None:
    with pytest.raises(ParameterError, match=f"parameter '{name}'"):
        check_graph_params(run_params(**kw), 2.1)


@pytest.fixture
def captured(monkeypatch) -> dict:
    """run_graph replaced: the keyword arguments the command line hands it."""
    got: dict = {}

    def fake(settings, **kw):
        got.update(dataclasses.asdict(settings), **kw)
        return {'speed': 0.1, 'efficiency': 0.01, 'E_yaw': 1.0, 'E_pitch': 0.1,
                'wall_time': 1.0, 'run_dir': 'x', 'gait': got['gait'], 'k_phi': 0.8,
                'lift_phase': 0.0, 'lift_windows': 1, 'pattern': 'family'}
    monkeypatch.setattr(run_graph_cli, 'run_graph', fake)
    return got


def test_the_settings_file_gives_the_pinned_pattern_and_options_win(captured, tmp_path) -> None:
    assert run_graph_cli.main(['--settings', 'best_pattern_f.yaml', '--run-dir',
                               str(tmp_path / 'r')]) == 0
    pinned = run_graph_cli.read_settings('best_pattern_f.yaml')
    assert captured['gait'] == pinned['gait'] == 'sinus_lifting'
    for key in ('alpha', 'omega', 'k_phi', 'lift_phase', 'lift_windows'):
        assert captured[key] == pinned[key], key  # exactly: repr round trip
    assert (captured['c_xo'], captured['c_yo']) == (0.1, 0.5)  # env f
    captured.clear()
    assert run_graph_cli.main(['--settings', 'best_pattern_f.yaml', '--lift-windows', '2',
                               '--run-dir', str(tmp_path / 's')]) == 0
    assert captured['lift_windows'] == 2 and captured['alpha'] == pinned['alpha']


@pytest.mark.parametrize('text, needle', [
    ('alpha: 1.0\nwindows: 2\n', "unknown option 'windows'"),
    ('- 1\n- 2\n', 'must be a YAML mapping'),
    ('alpha: [1, 2]\n', "'alpha' must be an option name"),
    ('lift_windows: two\n', '--lift-windows'),
    ('gait: crawl\n', '--gait'),
    ('alpha: 1\n  bad: [\n', 'not a readable YAML file'),
    (None, 'no such file'),
])
def test_bad_settings_files_are_one_line_and_exit_2(text, needle, tmp_path, capsys,
                                                     captured) -> None:
    path = tmp_path / 'settings.yaml'
    if text is not None:
        path.write_text(text)
    with pytest.raises(SystemExit) as exc:
        run_graph_cli.main(['--settings', str(path)])
    err = capsys.readouterr().err
    assert exc.value.code == 2 and needle in err and len(err.strip().splitlines()) == 1, err
    assert not captured


def test_bad_pattern_options_are_one_line_and_exit_2(capsys, tmp_path) -> None:
    code = run_graph_cli.main(['--gait', 'sinus_lifting', '--lift-windows', '9', '--run-dir',
                               str(tmp_path / 'r')])
    err = capsys.readouterr().err
    assert code == 2 and err.startswith('launcher: error: --lift-windows: ') and '[1, 4]' in err
    assert len(err.strip().splitlines()) == 1


# ------------------------------------------------------------------ the monitor's labels


def test_the_monitor_labels_the_pattern_and_lists_its_changes() -> None:
    mon = RunMonitor(N)
    mon.on_targets(GaitSegment(0, 'sinus_lifting', 0.9, 8.0, 2.0, 0.92))
    s = mon.summary(complete=False)
    assert (s['pattern'], s['lift_phase'], s['lift_windows']) == ('paper', 0.0, 1)
    mon.on_targets(GaitSegment(40, 'sinus_lifting', 0.9, 8.0, 2.0, 0.92, 3.0, 1))
    mon.on_targets(GaitSegment(80, 'sinus_lifting', 0.9, 8.0, 2.0, 0.8))  # k_phi only
    changes = mon.summary(complete=False)['changes']
    assert changes[0] == {'step': 40, 'gait': 'sinus_lifting', 'alpha': 0.9, 'omega': 8.0,
                          'T': 2.0, 'k_phi': 0.92, 'lift_phase': 3.0, 'lift_windows': 1,
                          'pattern': 'family'}
    assert changes[1]['pattern'] == 'family' and changes[1]['lift_windows'] == 1
    settings = mon.settings(complete=False)
    assert settings['pattern'] == 'paper' and settings['changes'] == changes
    for phase, windows in ((math.nan, 1), (0.0, 0)):
        with pytest.raises(ValueError, match='lift_phase, lift_windows'):
            mon.on_targets(GaitSegment(90, 'sinus_lifting', 0.9, 8.0, 2.0, 0.8, phase, windows))
    assert len(mon.segments) == 3


# ------------------------------------------------------------------ the pinned (f) pattern


def test_the_pinned_f_pattern_is_a_feasible_lifting_pattern_other_than_the_papers() -> None:
    s = run_graph_cli.read_settings('best_pattern_f.yaml')
    assert s['env'] == 'f'
    case = PatternCase(s['gait'], s['alpha'], s['omega'], 0.1, 0.5, k_phi=s['k_phi'],
                       phase=s['lift_phase'], windows=s['lift_windows'])
    assert not case.pattern.is_paper and case.pattern.lifts_any(2.0, N, 'serpenoid')
    assert feasibility(case.pattern, s['alpha']).feasible
