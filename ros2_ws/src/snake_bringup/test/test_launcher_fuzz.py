"""Property-based fuzz of the launcher's arguments: random values, NaN, inf, junk.

Every input either is refused with one line and exit 2 before anything starts, or passes
the checks (then the node executables are made unfindable, so nothing runs: exit 1); never a
traceback, and an accepted run is always bounded.
"""

import math

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from snake_bringup import launcher
from snake_bringup import run_graph as run_graph_cli
from snake_bringup.graph_params import MAX_STEPS, RunSettings, check_graph_params, graph_params
from snake_ros_common.parameters import ParameterError

NUM = st.one_of(st.floats(allow_nan=True, allow_infinity=True),
                st.sampled_from(['0', '-1', '1e308', '1e-300', 'nan', 'inf', 'x', '', '1,5']))
FUZZ = settings(max_examples=200, deadline=None,
                suppress_health_check=[HealthCheck.function_scoped_fixture,
                                       HealthCheck.too_slow])


@FUZZ
@given(alpha=st.floats(allow_nan=True), omega=st.floats(allow_nan=True),
       T=st.floats(allow_nan=True), periods=st.floats(allow_nan=True),
       dt=st.floats(allow_nan=True), c=st.floats(allow_nan=True),
       links=st.integers(-10, 100))
def test_accepted_runs_are_finite_and_bounded(alpha, omega, T, periods, dt, c, links) -> None:
    try:
        p = graph_params(RunSettings('sidewinding', alpha, omega, c, c, T=T, links=links,
                                     periods=periods, control_period=dt), 'b', 's')
        check_graph_params(p, periods)
    except ParameterError as exc:
        assert str(exc).startswith("parameter '")
        return
    except (ZeroDivisionError, OverflowError):
        pytest.fail('arithmetic error instead of a ParameterError')
    duration = p['gait']['duration']
    assert math.isfinite(duration) and 0 < duration / dt <= MAX_STEPS * (1 + 1e-12)
    assert 0 < alpha < links / (4 * T)


@FUZZ
@given(values=st.lists(st.tuples(st.sampled_from(
    ['--alpha', '--omega', '--T', '--periods', '--control-period', '--c-xo', '--c-yo',
     '--links', '--timeout', '--domain-id', '--gait', '--mode']), NUM), max_size=4))
def test_launcher_arguments_never_traceback(values, tmp_path_factory, monkeypatch,
                                            capsys) -> None:
    def unfindable(pkg, exe):
        raise FileNotFoundError(f'{pkg}/{exe} hidden by the test')
    monkeypatch.setattr(launcher, 'find_executable', unfindable)
    argv = ['--run-dir', str(tmp_path_factory.mktemp('run'))]
    for flag, value in values:
        argv += [flag, str(value)]
    try:
        code = run_graph_cli.main(argv)
    except SystemExit as exc:  # argparse: exit 2 with one line
        code = exc.code
    err = capsys.readouterr().err
    assert code in (1, 2), (argv, code, err)
    assert 'Traceback' not in err and len(err.strip().splitlines()) == 1, err
    if code == 1:
        assert 'hidden by the test' in err


@FUZZ
@given(text=st.one_of(
    st.text(max_size=300),
    st.integers(1, 5000).map(lambda n: '[' * n + ']' * n),  # deep nesting: RecursionError
    st.integers(1, 3000).map(lambda n: 'a: ' + '{b: ' * n + '1' + '}' * n),
    st.dictionaries(st.sampled_from(['alpha', 'omega', 'periods', 'k_phi', 'lift_phase',
                                     'lift-windows', 'gait', 'settings', 'nope', 'c_xo']),
                    NUM, max_size=4).map(lambda d: '\n'.join(f'{k}: {v}' for k, v in d.items()))))
def test_settings_files_never_traceback(text, tmp_path_factory, monkeypatch, capsys) -> None:
    """A settings file, whatever it holds, is one line and exit 1 or 2."""
    def unfindable(pkg, exe):
        raise FileNotFoundError(f'{pkg}/{exe} hidden by the test')
    monkeypatch.setattr(launcher, 'find_executable', unfindable)
    folder = tmp_path_factory.mktemp('settings')
    (folder / 's.yaml').write_text(text)
    argv = ['--run-dir', str(folder / 'run'), '--settings', str(folder / 's.yaml')]
    try:
        code = run_graph_cli.main(argv)
    except SystemExit as exc:
        code = exc.code
    err = capsys.readouterr().err
    assert code in (1, 2), (text[:200], code, err)
    assert 'Traceback' not in err and len(err.strip().splitlines()) == 1, err
