"""The node parameters of one run, built in one place for launcher.py and launch/snake.launch.py
from one RunSettings, and checked against the nodes' own parameter tables before anything
starts (no rclpy). The run's fields, their defaults and ranges are the table of
snake_model.fields; the launch file's arguments are built from it too (launch_arguments).

The run's work is bounded: at most MAX_STEPS control steps (periods 2 pi / omega / control
period), so a run with a huge ``periods`` or a tiny ``omega`` is refused up front.
"""

from __future__ import annotations

import dataclasses
import math
import re
from dataclasses import dataclass
from pathlib import Path

from snake_gait_controller.gait_params import check_gait_values, gait_params
from snake_model.fields import FIELDS, LAUNCH, LAUNCHER, fields_of
from snake_model.physics.environments import ENVIRONMENTS
from snake_model.spec import run_time
from snake_ros_common.parameters import Param, ParameterError, field_params
from snake_sim.simulator_params import simulator_params

NODES = (  # (name, package, executable); started in this order
    ('energy_monitor', 'snake_gait_controller', 'energy_monitor'),
    ('torque', 'snake_gait_controller', 'torque'),
    ('simulator', 'snake_sim', 'simulator'),
    ('gait', 'snake_gait_controller', 'gait'),
)
MAX_STEPS = 1_000_000  # control steps of one run at most (100 min of sim time at 10 ms)


def run_steps(periods: float, omega: float, control_period: float) -> float:
    """Control steps of a run of ``periods`` gait periods (t_end = periods 2 pi / omega)."""
    return run_time(periods, omega) / control_period if omega > 0 else math.inf


def check_periods(periods: float) -> None:
    """Raise ParameterError unless ``periods`` is in the table's range (as offline)."""
    f = FIELDS['periods']
    if periods not in f.range:
        raise ParameterError(f"parameter 'periods' must be in {f.allowed()}; got {periods!r}")


def check_run(periods: float, omega: float, control_period: float) -> None:
    """Raise ParameterError unless the run ends, within MAX_STEPS control steps."""
    if not (math.isfinite(periods) and periods > 0):
        raise ParameterError(f"parameter 'periods' must be in (0, inf) (a run that ends); "
                             f"got {periods!r}")
    if omega > 0 and control_period > 0 and not run_steps(periods, omega,
                                                          control_period) <= MAX_STEPS:
        p_max = MAX_STEPS * control_period * omega / (2.0 * math.pi)
        raise ParameterError(f"parameter 'periods' must be in (0, {p_max:.6g}] for omega="
                             f"{omega:g} and control_period={control_period:g} (at most "
                             f"{MAX_STEPS:,} control steps); got {periods!r}")


_D = {f.name: f.default for f in fields_of(LAUNCHER)}


@dataclass(frozen=True)
class RunSettings:
    """The settings of one run of the graph: the table's launcher fields (snake_model.fields,
    ``where`` LAUNCHER), each with the table's default; the preset ``env`` is resolved into
    c_xo, c_yo by the command line and the launch file. Not checked here:
    check_graph_params checks the node parameters built from it, against the nodes' tables,
    with one ParameterError naming the parameter and its range.

    The grounding rule: the gait's criterion (direction test on for sidewinding), threshold
    ``k_phi`` (<= 0: the gait's), lifting-wave phase offset and windows per wave
    (lifting_patterns; 0 and 1: the paper's). The friction law (viscous, the paper's, or
    coulomb with its slip speed) and the ``engine`` (planar, or mujoco: snake_mujoco's 3D
    model) go to the simulator; ``namespace`` is every node's (launcher.run_graph)."""

    gait: str = _D['gait']
    alpha: float = _D['alpha']
    omega: float = _D['omega']
    c_xo: float = _D['c_xo']
    c_yo: float = _D['c_yo']
    T: float = _D['T']
    links: int = _D['links']
    periods: float = _D['periods']
    control_period: float = _D['control_period']
    mode: str = _D['mode']
    storage: str = _D['storage']
    k_phi: float = _D['k_phi']
    lift_phase: float = _D['lift_phase']
    lift_windows: int = _D['lift_windows']
    friction: str = _D['friction']
    slip_speed: float = _D['slip_speed']
    engine: str = _D['engine']
    namespace: str = _D['namespace']
    dds_guard: str = _D['dds_guard']

    def replace(self, **changes) -> RunSettings:
        return dataclasses.replace(self, **changes)


def settings_of(settings: RunSettings | None, fields: dict) -> RunSettings:
    """``settings`` with ``fields`` (keyword arguments of the older calls) replaced; a
    TypeError names an unknown one."""
    base = RunSettings() if settings is None else settings
    if not isinstance(base, RunSettings):
        raise TypeError(f'expected RunSettings, got {type(base).__name__}')
    return base.replace(**fields) if fields else base


def graph_params(settings: RunSettings | None = None, bag_path: Path | str = '',
                 summary_path: Path | str = '', **fields) -> dict[str, dict]:
    """Parameters of each node for one run of ``settings`` (keyword ``fields`` replace some
    of them: ``graph_params(gait='sinus_lifting', ...)``); bag_path '': no bag, nobody waits
    for the monitor."""
    s = settings_of(settings, fields)
    duration = run_time(s.periods, s.omega) if _positive(s.omega) else math.nan  # checked later
    common = {'links': _number(s.links, int), 'control_period': _number(s.control_period, float),
              'mode': s.mode}
    recording = bool(str(bag_path))
    monitor = ',energy_monitor' if recording else ''
    return {
        'simulator': {**common, 'c_xo': _number(s.c_xo, float), 'c_yo': _number(s.c_yo, float),
                      'friction': s.friction, 'engine': s.engine,
                      'slip_speed': _number(s.slip_speed, float),
                      'wait_for': monitor.lstrip(',')},
        # sim time only where a node reads its clock: the free-run gait (a sim-time timer); the
        # energy monitor records /clock (raw) and reads no clock. In lockstep the gait takes
        # /clock as the simulator's progress (a subscription of its own, not sim time) and the
        # torque node never reads a clock: every /clock subscriber is one more delivery (and
        # wake-up) per /clock message on the simulator's path.
        'gait': {**common, 'use_sim_time': s.mode == 'free_run',
                 'wait_for': 'simulator,torque' + monitor,
                 'gait': s.gait, 'alpha': _number(s.alpha, float),
                 'omega': _number(s.omega, float), 'T': _number(s.T, float),
                 'duration': duration,
                 'k_phi': _number(s.k_phi, float), 'lift_phase': _number(s.lift_phase, float),
                 'lift_windows': _number(s.lift_windows, int)},
        'torque': {'links': common['links'], 'use_sim_time': False,
                   'wait_for': 'simulator' + monitor},
        'energy_monitor': {'links': common['links'], 'use_sim_time': False,
                           'bag_path': str(bag_path), 'storage': s.storage,
                           'duration': duration, 'control_period': common['control_period'],
                           'mode': s.mode, 'dds_guard': s.dds_guard,
                           **({'summary_path': str(summary_path)} if summary_path else {})},
    }


def launch_arguments() -> list[dict[str, str]]:
    """The launch file's arguments, as DeclareLaunchArgument's keywords (name, default_value,
    description): every field the table gives to LAUNCH, its default as launch text (a bool
    as 'true'/'false'), its description with unit and range."""
    return [{'name': f.name, 'default_value': _text(f.default), 'description': f.help()}
            for f in fields_of(LAUNCH)]


def settings_from_launch(args: dict[str, str]) -> RunSettings:
    """The RunSettings of the launch file's argument texts (launch_arguments' names): env
    gives c_xo, c_yo; a text that is not a number of its field's type is a ParameterError
    naming it."""
    values = {}
    for f in fields_of(LAUNCH):
        if f.name not in _RUN or f.name not in args:
            continue
        text = args[f.name]
        if f.type in (int, float):
            try:
                values[f.name] = f.type(text)
            except ValueError:
                kind = 'an integer' if f.type is int else 'a number'
                raise ParameterError(f"parameter '{f.name}' must be {kind} in {f.allowed()}; "
                                     f"got {text!r}") from None
        else:
            values[f.name] = text
    env = args.get('env', FIELDS['env'].default)
    if env not in ENVIRONMENTS:
        raise ParameterError(f"parameter 'env' must be {FIELDS['env'].allowed()}; got {env!r}")
    values['c_xo'], values['c_yo'] = ENVIRONMENTS[env]
    return RunSettings(**values)


_RUN = frozenset(f.name for f in dataclasses.fields(RunSettings))


def _text(value) -> str:
    return ('true' if value else 'false') if isinstance(value, bool) else str(value)


def _positive(value) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool) and value > 0


_NAMESPACE = re.compile(r'(/[A-Za-z_][A-Za-z0-9_]*)*')


def check_namespace(namespace: str) -> str:
    """The ROS namespace of a run, fully qualified ('' : the root; 'snake1' -> '/snake1');
    ParameterError unless its tokens are ROS names (letters, digits, '_', not a digit first)."""
    ns = '/' + str(namespace).strip('/') if str(namespace).strip('/') else ''
    if not _NAMESPACE.fullmatch(ns):
        raise ParameterError(f"parameter 'namespace' must be a ROS namespace ('/'-separated "
                             f"names of letters, digits and '_'); got {namespace!r}")
    return ns


def node_remaps(namespace: str, params: dict) -> list[tuple[str, str]]:
    """The remappings of a node with ``params`` in ``namespace`` (check_namespace'd): none in
    the root; under a namespace a node with use_sim_time reads the snake's own clock, as
    rclpy's TimeSource subscribes to the absolute /clock (topics.py)."""
    if namespace and params.get('use_sim_time'):
        return [('/clock', f'{namespace}/clock')]
    return []


def _number(value, kind: type):
    """value as a float or int where it is one (bools, strings, 1.5 windows left for the
    table's check to refuse, naming the parameter)."""
    if isinstance(value, bool) or not isinstance(value, int | float):
        return value
    if kind is int:
        return int(value) if float(value).is_integer() else value
    return float(value)


def _check_table(values: dict, table: list[Param]) -> None:
    specs = {p.name: p for p in table}
    for name, value in values.items():
        if name in specs:
            specs[name].check(value)


def check_graph_params(params: dict[str, dict], periods: float) -> None:
    """Raise ParameterError (naming the parameter and its range) for the first invalid value."""
    gait = params['gait']
    _check_table(params['simulator'], simulator_params())
    _check_table({k: v for k, v in gait.items() if k != 'duration'}, gait_params())
    for node in ('torque', 'energy_monitor'):  # their run fields (rclpy-free tables); the
        # duration is the periods' (check_periods, check_run)
        _check_table(params[node], field_params(node, [
            k for k in params[node] if k in FIELDS and node in FIELDS[k].where
            and k != 'duration']))
    check_periods(periods)
    check_run(periods, gait['omega'], gait['control_period'])
    full = {p.name: p.default for p in gait_params()}
    full.update(gait)
    check_gait_values(full)
