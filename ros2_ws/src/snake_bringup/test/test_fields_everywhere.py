"""Every place a run field is taken, against the one table (snake_model.fields): each node
parameter refuses exactly outside the field's range for that node (both ends, open or
closed) and carries its default and choices; the launcher's options, the launch file's
arguments and `simulate`'s options refuse exactly outside the table's range, with one line
naming the option; the launch arguments and the RunSettings fields are exactly the table's;
and a planted wrong range is caught by these probes."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import pytest
from _launch_stubs import load_launch_file
from _range_edges import edges
from snake_bringup import launcher
from snake_bringup import run_graph as run_graph_cli
from snake_bringup.graph_params import RunSettings, launch_arguments
from snake_gait_controller.gait_params import gait_params
from snake_gait_controller.monitor_interface import monitor_params
from snake_model.fields import FIELDS, LAUNCH, LAUNCHER, Range, fields_of
from snake_ros_common.parameters import Param, ParameterError, robot_params
from snake_sim.simulator_params import simulator_params

TABLES = {'gait': gait_params, 'simulator': simulator_params,
          'energy_monitor': monitor_params, 'torque': lambda: robot_params('torque')}


def mismatches(refuses, r: Range, kind: type) -> list:
    """The edge values of ``r`` where ``refuses(value)`` disagrees with the range."""
    return [v for v in edges(r, kind) if refuses(v) != (v not in r)]


def param_refuses(p: Param):
    def refuses(value) -> bool:
        try:
            p.check(value)
        except ParameterError:
            return True
        return False
    return refuses


# ----------------------------------------------------------------------------- node tables


@pytest.mark.parametrize('node', sorted(TABLES))
def test_every_node_declares_exactly_its_fields_as_the_table_says(node) -> None:
    table = {p.name: p for p in TABLES[node]()}
    assert {n for n in table if n in FIELDS} == {f.name for f in fields_of(node)}
    for f in fields_of(node):
        p, use = table[f.name], f.node_use(node)
        assert p.default == use.default and type(p.default) is f.type, f.name
        assert p.choices == tuple(use.choices) and p.read_only == f.read_only, f.name
        if use.range is not None:
            assert mismatches(param_refuses(p), use.range, f.type) == [], (node, f.name)
            d = p.descriptor()  # what `ros2 param describe` shows: the closed range
            ranges = d.floating_point_range if f.type is float else d.integer_range
            if use.range.lo is not None and use.range.hi is not None:
                assert (ranges[0].from_value, ranges[0].to_value) == (use.range.lo,
                                                                       use.range.hi)


def test_a_planted_wrong_range_is_caught() -> None:
    omega, c_xo = FIELDS['omega'], FIELDS['c_xo']
    wide = Param('omega', 5.0, 'omega', 1e-3, 2e3)  # hi wrong
    closed = Param('c_xo', 0.1, 'c_xo', 0.0, 100.0)  # lo closed where the table's is open
    assert mismatches(param_refuses(wide), omega.range, float)
    assert mismatches(param_refuses(closed), c_xo.range, float) == [0.0]
    shifted = Param('lift_windows', 1, 'm', 1, 5)
    assert mismatches(param_refuses(shifted), FIELDS['lift_windows'].range, int) == [5]


def test_the_bag_storages_are_the_table_choices() -> None:
    from snake_bags.recorder import STORAGES
    assert FIELDS['storage'].choices == tuple(STORAGES)


# ------------------------------------------------------------------------------- launcher


def test_run_settings_are_the_launcher_fields_with_the_table_defaults() -> None:
    names = [f.name for f in dataclasses.fields(RunSettings)]
    assert set(names) == {f.name for f in fields_of(LAUNCHER)} - {'env'}  # env: c_xo, c_yo
    for f in dataclasses.fields(RunSettings):
        assert f.default == FIELDS[f.name].default, f.name
    with pytest.raises(dataclasses.FrozenInstanceError):
        RunSettings().alpha = 2.0  # type: ignore[misc]


def _launcher(args: list[str], tmp_path: Path, monkeypatch, capsys) -> tuple[int, str]:
    def unfindable(pkg, exe):  # the checks passed: nothing starts
        raise FileNotFoundError(f'{pkg}/{exe} hidden by the test')
    monkeypatch.setattr(launcher, 'find_executable', unfindable)
    run_dir = tmp_path / f'run{len(list(tmp_path.iterdir()))}'
    try:
        code = run_graph_cli.main(['--run-dir', str(run_dir), *args])
    except SystemExit as exc:
        code = exc.code
    return code, capsys.readouterr().err


# extra options under which a field's table range is the only bound on it
CONTEXT = {'alpha': ['--links', '64', '--T', '1'],  # n/(4T) = 16, the gait node's bound
           'c_xo': ['--c-yo', '0.5'], 'c_yo': ['--c-xo', '0.1']}
LAUNCHER_NUMBERS = [f for f in fields_of(LAUNCHER) if f.range is not None]


@pytest.mark.parametrize('f', LAUNCHER_NUMBERS, ids=lambda f: f.name)
def test_launcher_options_refuse_exactly_outside_the_gait_nodes_or_the_table_range(
        f, tmp_path, monkeypatch, capsys) -> None:
    # what the graph takes: the node's range where a node widens it (k_phi <= 0: the gait's)
    node = next((n for n in ('gait', 'simulator') if n in f.where), None)
    r = f.node_use(node).range if node else f.range

    def refuses(value) -> bool:
        code, err = _launcher([f'{f.flag}={value!r}', *CONTEXT.get(f.name, [])], tmp_path,
                              monkeypatch, capsys)
        assert len(err.strip().splitlines()) == 1 and 'Traceback' not in err, err
        if code == 2 and f"{f.flag}: parameter '{f.name}' must be" in err:
            return True
        assert code in (1, 2), err  # accepted (nothing to start), or refused for another
        return False  # reason: another field, a step budget, a rule that grounds no link
    assert mismatches(refuses, r, f.type) == []
    if f.name == 'k_phi':  # and the gait's cross check: <= 0 the gait's own, then the table's
        lo = f.range.lo
        assert not refuses(0.0) and refuses(math.nextafter(lo, 0.0)) and not refuses(lo)


# ---------------------------------------------------------------------------- launch file


@pytest.fixture
def launch_file(monkeypatch):
    return load_launch_file(monkeypatch, 'snake_launch_fields')


def test_the_launch_arguments_are_exactly_the_table_launch_fields(launch_file) -> None:
    declared = [a for a in launch_file.generate_launch_description().args[0]
                if type(a).__name__ == 'DeclareLaunchArgument']
    table = fields_of(LAUNCH)
    assert [a.kw['name'] for a in declared] == [f.name for f in table]
    for a, f in zip(declared, table, strict=True):
        default = ('true' if f.default else 'false') if f.type is bool else str(f.default)
        assert a.kw['default_value'] == default and a.kw['description'] == f.help()
    assert launch_file.ARGS == {a['name']: a['default_value'] for a in launch_arguments()}


@pytest.mark.parametrize('f', [f for f in fields_of(LAUNCH) if f.range is not None],
                         ids=lambda f: f.name)
def test_launch_arguments_refuse_exactly_outside_the_range(f, launch_file) -> None:
    node = next((n for n in ('gait', 'simulator') if n in f.where), None)
    r = f.node_use(node).range if node else f.range
    context = {'alpha': {'links': '64', 'T': '1.0'}}.get(f.name, {})

    def refuses(value) -> bool:
        try:
            launch_file._nodes({**launch_file.ARGS, **context, f.name: str(value)})
        except ParameterError as exc:
            return str(exc).startswith(f"parameter '{f.name}' must be")
        return False
    assert mismatches(refuses, r, f.type) == []


def test_a_launch_argument_that_is_no_number_names_itself(launch_file) -> None:
    wanted = r"^parameter 'lift_windows' must be an integer in \[1, 4\]; got 'two'"
    with pytest.raises(ParameterError, match=wanted):
        launch_file._nodes({**launch_file.ARGS, 'lift_windows': 'two'})
    with pytest.raises(ParameterError, match=r"^parameter 'env' must be one of a, "):
        launch_file._nodes({**launch_file.ARGS, 'env': 'z'})
