"""The run and case fields in one table: name, default, range, unit, description, type and
where each applies. Everything that takes one of these values is built from here:

- ``Case``'s checks (``check_case_value``; engine/case.py),
- the offline CLIs' options (snake_study.cli.common.add_field_arguments) and their range
  checks (``check_input``),
- the nodes' parameter tables (snake_ros_common.parameters.field_params),
- the launcher's options, the launch file's arguments and the run settings of one graph run
  (snake_bringup.graph_params: launch_arguments, RunSettings).

No rclpy here: the table is data, its checks raise ValueError; add_field_arguments fills an
argparse parser it is given.

A field's ``range`` is what a user may give (closed ends unless ``lo_open``/``hi_open``); the
engine (Case) takes its closure (c_xo = 0: the frictionless checks of the physics). A node may
declare a field with another default, a wider range or other choices where a value outside
the user's range means something to it (k_phi <= 0: the gait's own; duration 0: endless):
that is a ``NodeUse`` in the field's ``nodes``, written here, beside the field.

To add a field: one ``Field(...)`` in FIELDS with ``where`` naming its places; the builders
pick it up (a node's table, the CLI that lists it in add_field_arguments, the launch file, the
run settings), and tests/test_fields checks every place against the table.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any

import numpy as np

from snake_model.description import DEFAULT_LIFT_HEIGHT
from snake_model.energy import DEFAULT_READING, READINGS
from snake_model.physics.environments import ENVIRONMENTS
from snake_model.physics.friction import (
    DEFAULT_LAW,
    LAWS,
    SLIP_SPEED,
    SLIP_SPEED_RANGE,
    check_slip_speed,
)
from snake_model.physics.implicit import CONVERGED_STEPS_PER_PERIOD
from snake_model.physics.robot import N_LINKS_RANGE, Robot
from snake_model.spec import END_LINKS, GAITS, check_alpha

# The integrator and steps per period a run takes where it names none: the one place of the
# rule. Coulomb friction runs the converged law, the set-valued step (epsilon = 0) at
# CONVERGED_STEPS_PER_PERIOD (every check case within 1e-3 of its limit: docs/model.md, "The
# epsilon -> 0 limit"); the viscous law RK4. An implicit integrator (implicit, set-valued)
# without its own steps takes the converged steps, RK4 its RK4_STEPS_PER_PERIOD.
INTEGRATOR_CHOICES = ('rk4', 'implicit', 'set-valued')
IMPLICIT_INTEGRATORS = ('implicit', 'set-valued')
RK4_STEPS_PER_PERIOD = 128  # RK4 steps per gait period (more where friction needs it)
DEFAULT_INTEGRATOR = {'coulomb': 'set-valued'}  # a law not named here: rk4


def run_integrator(friction: str, integrator: str | None = None,
                   steps_per_period: int | None = None) -> tuple[str, int]:
    """(integrator, steps_per_period) of a run on the law ``friction``: those given, or where
    None the defaults: coulomb set-valued, any other law rk4; an implicit integrator
    CONVERGED_STEPS_PER_PERIOD steps per period, rk4 RK4_STEPS_PER_PERIOD."""
    if integrator is None:
        integrator = DEFAULT_INTEGRATOR.get(friction, 'rk4')
    if steps_per_period is None:
        steps_per_period = (CONVERGED_STEPS_PER_PERIOD if integrator in IMPLICIT_INTEGRATORS
                            else RK4_STEPS_PER_PERIOD)
    return integrator, steps_per_period


MAX_WINDOWS = 4  # lifting windows per curvature wave, at most (lifting_patterns)

# the places a field applies to, besides node names
CASE, CLI, LAUNCHER, LAUNCH = 'case', 'cli', 'launcher', 'launch'
NODES = ('gait', 'torque', 'simulator', 'energy_monitor')
PLACES = frozenset((CASE, CLI, LAUNCHER, LAUNCH, *NODES))


@dataclass(frozen=True)
class Range:
    """[lo, hi], each end open where ``lo_open``/``hi_open``; None: unbounded."""

    lo: float | None
    hi: float | None
    lo_open: bool = False
    hi_open: bool = False

    def __contains__(self, value) -> bool:
        if not isinstance(value, int | float):
            return False
        if not math.isfinite(value):
            return False
        if self.lo is not None and (value < self.lo or (self.lo_open and value == self.lo)):
            return False
        return not (self.hi is not None
                    and (value > self.hi or (self.hi_open and value == self.hi)))

    def closure(self) -> Range:
        return Range(self.lo, self.hi)

    def text(self) -> str:
        """'[0.001, 1000]', '(0, 100]', ..."""
        lo = '-inf' if self.lo is None else f'{self.lo:g}'
        hi = 'inf' if self.hi is None else f'{self.hi:g}'
        left = '(' if self.lo_open or self.lo is None else '['
        return f"{left}{lo}, {hi}{')' if self.hi_open or self.hi is None else ']'}"


@dataclass(frozen=True)
class NodeUse:
    """How one node declares a field where it differs from the field: its default, its range
    or choices (None: the field's) and what the extra values mean (``note``, appended to the
    description)."""

    default: Any = None
    range: Range | None = None
    choices: tuple | None = None
    note: str = ''


@dataclass(frozen=True)
class Field:
    """One run or case field. ``type`` is float, int, str or bool; numbers have a ``range``,
    words may have ``choices``. ``where``: the places it applies to (CASE: a Case field checked
    by the engine; CLI: an offline tool's option; LAUNCHER: the launcher's option and a
    RunSettings field; LAUNCH: a launch-file argument; a node's name: a parameter of that
    node). ``read_only``: the nodes take it at start-up only."""

    name: str
    default: Any
    description: str
    type: type = float
    unit: str = ''
    range: Range | None = None
    choices: tuple = ()
    where: frozenset = frozenset()
    read_only: bool = False
    nodes: Mapping[str, NodeUse] = field(default_factory=dict)
    bound: str = ''  # the range in words where other fields bound it: alpha < n/(4T)

    def __post_init__(self) -> None:
        unknown = set(self.where) - PLACES
        if unknown or set(self.nodes) - set(self.where):
            raise ValueError(f'field {self.name}: unknown places {sorted(unknown)} or node '
                             f'uses outside where')
        object.__setattr__(self, 'where', frozenset(self.where))
        object.__setattr__(self, 'nodes', MappingProxyType(dict(self.nodes)))

    @property
    def flag(self) -> str:
        """The command-line option: '--c-xo' for c_xo."""
        return '--' + self.name.replace('_', '-')

    def allowed(self) -> str:
        """'[0.001, 1000] rad/s', 'one of a, b', ...: the values a user may give."""
        if self.choices:
            return 'one of ' + ', '.join(str(c) for c in self.choices)
        if self.range is None:
            return f'a {self.type.__name__}'
        return self.range.text() + (f' {self.unit}' if self.unit else '')

    def help(self) -> str:
        """An option's help text: 'description [unit], range' (or its choices)."""
        unit = f' [{self.unit}]' if self.unit else ''
        allowed = (self.bound or self.range.text() if self.range is not None
                   and not self.choices else self.allowed())
        return f'{self.description}{unit}, {allowed}'

    def node_use(self, node: str) -> NodeUse:
        """The field as ``node`` declares it: default, range, choices, note all filled in."""
        use = self.nodes.get(node, NodeUse())
        return NodeUse(self.default if use.default is None else use.default,
                       self.range if use.range is None else use.range,
                       self.choices if use.choices is None else use.choices, use.note)

    def check(self, value, unit: str | None = None, closed: bool = False):
        """``value`` if it is allowed, else ValueError: '<name> must be [> 0 and ]in [lo, hi]
        <unit>; got <value>' (choices: 'must be one of ...'). ``closed``: the range's closure
        (the engine's check, Case); ``unit``: another unit to name (None: the field's)."""
        if self.choices:
            if value not in self.choices:
                raise ValueError(f"{self.name} must be one of {', '.join(self.choices)}; "
                                 f"got {value!r}")
            return value
        if self.range is None:  # a word without choices (namespace): checked where it is used
            return value
        r = self.range.closure() if closed else self.range
        if value not in r:
            unit = (f' {self.unit}' if self.unit else '') if unit is None else unit
            sign = '> 0 and ' if r.lo is not None and r.lo > 0 else ''
            raise ValueError(f'{self.name} must be {sign}in {r.text()}{unit}; got {value!r}')
        return value


_ROBOT = Robot()
_GRAPH = (LAUNCHER, LAUNCH)  # a graph run's settings: the launcher's and the launch file's

FIELDS: dict[str, Field] = {f.name: f for f in (
    Field('gait', 'sidewinding', 'gait whose grounding criterion makes the masks', str,
          choices=GAITS, where={CASE, CLI, *_GRAPH, 'gait'}),
    Field('alpha', 1.0, 'winding angle alpha', unit='rad', range=Range(0.0, None, lo_open=True),
          bound='(0, links/(4T)), so that every |phi| < pi/2',
          where={CASE, CLI, *_GRAPH, 'gait'},
          nodes={'gait': NodeUse(range=Range(0.0, 16.0, True, True))}),
    Field('omega', 5.0, 'bending angular frequency', unit='rad/s', range=Range(1e-3, 1e3),
          where={CASE, CLI, *_GRAPH, 'gait'}),
    Field('T', 2.0, 'spatial frequency: serpenoid waves per body length',
          range=Range(0.05, 64.0), where={CASE, CLI, *_GRAPH, 'gait'}),
    Field('env', 'f', 'friction preset of sec V.D, (c_xo, c_yo)', str,
          choices=tuple(sorted(ENVIRONMENTS)), where={CLI, *_GRAPH, 'simulator'},
          nodes={'simulator': NodeUse('', choices=('', *ENVIRONMENTS),
                                      note="'': use c_xo, c_yo")}),
    Field('c_xo', 0.1, 'tangential friction coefficient (coulomb: mu_x, no unit)',
          unit='s/m', range=Range(0.0, 100.0, lo_open=True),
          where={CASE, CLI, LAUNCHER, 'simulator'}),
    Field('c_yo', 0.5, 'normal friction coefficient (coulomb: mu_y, no unit)',
          unit='s/m', range=Range(0.0, 100.0, lo_open=True),
          where={CASE, CLI, LAUNCHER, 'simulator'}),
    Field('friction', DEFAULT_LAW, "friction law: viscous (the paper's; c_xo, c_yo in s/m) or "
          'coulomb (c_xo, c_yo are friction coefficients)', str, choices=tuple(LAWS),
          where={CASE, CLI, *_GRAPH, 'simulator'}, read_only=True),
    Field('slip_speed', SLIP_SPEED, "coulomb: the regularisation's slip speed epsilon",
          unit='m/s', range=Range(*SLIP_SPEED_RANGE), where={CASE, CLI, LAUNCHER, 'simulator'},
          read_only=True),
    Field('integrator', None, 'rk4 (explicit, its step bound by the slip speed), or for '
          'coulomb implicit (physics.implicit: backward-Euler friction, Richardson-'
          'extrapolated) or set-valued (the same step on the unregularised law, epsilon = 0; '
          'slip_speed unused); none given: the law\'s (run_integrator: coulomb set-valued, '
          'viscous rk4)',
          str, choices=INTEGRATOR_CHOICES, where={CASE, CLI}, read_only=True),
    Field('links', _ROBOT.n, 'number of links n', int, range=Range(*N_LINKS_RANGE),
          where={CASE, CLI, *_GRAPH, *NODES}, read_only=True),
    # the nodes take any positive robot (their range open at 0), the offline tools the
    # study's: two ranges, both here
    Field('mass', _ROBOT.m, 'link mass m', unit='kg', range=Range(1e-3, 1e3),
          where={CLI, 'simulator', 'torque'}, read_only=True,
          nodes={n: NodeUse(range=Range(0.0, 1e3, lo_open=True)) for n in ('simulator',
                                                                            'torque')}),
    Field('half_length', _ROBOT.l, 'half link length l', unit='m', range=Range(1e-3, 10.0),
          where={CLI, 'simulator', 'torque'}, read_only=True,
          nodes={n: NodeUse(range=Range(0.0, 10.0, lo_open=True)) for n in ('simulator',
                                                                            'torque')}),
    Field('periods', 2.1, 'gait periods 2 pi/omega simulated', range=Range(1e-3, 1e3),
          where={CASE, CLI, *_GRAPH, 'energy_monitor'}, read_only=True,
          nodes={'energy_monitor': NodeUse(0.0, Range(0.0, 1e6), note='0: endless, or '
                                           'duration')}),
    Field('duration', 0.0, "run length in sim seconds (the gait's last step shortened to end "
          'on it)', unit='s', range=Range(0.0, 1e6), where={'gait', 'energy_monitor'},
          read_only=True, nodes={'gait': NodeUse(note='0: endless'),
                                 'energy_monitor': NodeUse(note='0: use periods')}),
    Field('end_links', 'serpenoid', 'end-link convention of the grounding criteria (phi_0, '
          'phi_n)', str, choices=END_LINKS, where={CASE, CLI, 'gait'}),
    Field('k_phi', 0.0, 'grounding threshold factor', range=Range(1e-3, 1.0),
          where={CASE, CLI, *_GRAPH, 'gait'},
          nodes={'gait': NodeUse(range=Range(-1.0, 1.0), note="<= 0: the gait's own")}),
    Field('lift_phase', 0.0, "lifting pattern: phase offset delta of the lifting wave (0: the "
          "paper's criteria)", unit='rad', range=Range(0.0, 2.0 * math.pi, hi_open=True),
          where={*_GRAPH, 'gait'}),
    Field('lift_windows', 1, "lifting pattern: lifting windows per curvature wave m (1: the "
          "paper's criteria)", int, range=Range(1, MAX_WINDOWS), where={*_GRAPH, 'gait'}),
    Field('steps_per_period', None, 'steps per gait period (RK4: more where friction needs '
          'it); none given: the integrator\'s (run_integrator: rk4 128, implicit and '
          'set-valued the converged CONVERGED_STEPS_PER_PERIOD)',
          int, range=Range(8, 100_000), where={CASE, CLI}),
    Field('energy_reading', DEFAULT_READING, "eq 41's heat with the joint torque or the "
          'motor-side torque tau/r_m', str, choices=READINGS,
          where={CASE, CLI, 'energy_monitor'}, read_only=True),
    Field('control_period', 0.01, 'control step dt', unit='s', range=Range(0.0005, 1.0),
          where={*_GRAPH, 'gait', 'simulator', 'energy_monitor'}, read_only=True,
          nodes={'energy_monitor': NodeUse(0.0, Range(0.0, 1.0), note='the grid the state '
                                           'stamps must be on; 0: not checked')}),
    Field('mode', 'lockstep', 'lockstep: paced by the simulator, which waits for the '
          'commands of each step; free_run: wall timer at real_time_factor', str,
          choices=('lockstep', 'free_run'), where={*_GRAPH, 'gait', 'simulator',
                                                   'energy_monitor'}, read_only=True),
    Field('engine', 'planar', "physics: planar (the paper's model; received pitch torques are "
          "checked against the equilibrium and fall back when missing) or mujoco "
          "(snake_mujoco's 3D model: the pitch servos realise the mask, /sim/normal_forces "
          "holds the measured contact forces, the torque node's equilibrium is a prediction)",
          str, choices=('planar', 'mujoco'), where={CLI, *_GRAPH, 'simulator'},
          read_only=True),
    Field('storage', 'mcap', 'bag storage plugin', str, choices=('mcap', 'sqlite3'),
          where={*_GRAPH, 'energy_monitor'}, read_only=True),
    Field('lift_height', DEFAULT_LIFT_HEIGHT, 'tf: a link the mask lifts is drawn this high '
          'above the ground (0: every link on the ground)', unit='m', range=Range(0.0, 1.0),
          where={'simulator'}, read_only=True),
    Field('namespace', '', "ROS namespace of the snake's nodes and topics ('': the root)", str,
          where={*_GRAPH}),
    Field('dds_guard', 'partition', "partition: the run's readers in a DDS partition of their "
          "own, so no writer outside the run reaches them; none: DDS as configured (a foreign "
          "writer is then delivered, and still makes the run not clean)", str,
          choices=('partition', 'none'), where={*_GRAPH, 'energy_monitor'}, read_only=True),
    Field('bag', '', "bag directory to create ('': record nothing)", str, where={LAUNCH}),
    Field('rviz', False, 'start RViz2 with rviz/snake.rviz', bool, where={LAUNCH}),
)}


def fields_of(place: str) -> list[Field]:
    """The fields that apply to ``place`` (CASE, CLI, LAUNCHER, LAUNCH or a node), in table
    order."""
    return [f for f in FIELDS.values() if place in f.where]


def check_case(case) -> None:
    """ValueError for the first field of ``case`` (an object with the CASE fields as
    attributes) that is not allowed, in table order (alpha last: its bound n/(4T) needs links
    and T). The engine's checks: closed ranges; k_phi None is the gait's own; links by Robot,
    slip_speed by friction, alpha by spec.check_alpha (their own one-line messages)."""
    for f in fields_of(CASE):
        value = getattr(case, f.name)
        if f.name == 'alpha' or (f.name == 'k_phi' and value is None):
            continue
        if f.name == 'links':
            Robot(n=value)
        elif f.name == 'slip_speed':
            check_slip_speed(value)
        elif f.type is int and not isinstance(value, int | np.integer):
            raise ValueError(f'{f.name} must be an integer; got {value!r}')
        else:
            f.check(value, closed=True)
    check_alpha(case.alpha, case.links, case.T)


# the finite user ranges, as (lo, hi), of the fields a Case or a CLI checks (alpha's bound,
# n/(4T), is check_alpha's)
RANGES: dict[str, tuple[float, float]] = {
    f.name: (f.range.lo, f.range.hi) for f in FIELDS.values()
    if f.range is not None and f.range.lo is not None and f.range.hi is not None
    and (CASE in f.where or CLI in f.where)}
# the ranges open at their lower end, (lo, hi]
OPEN_LOW: frozenset[str] = frozenset(name for name in RANGES if FIELDS[name].range.lo_open)


def check_range(name: str, value: float, unit: str | None = None) -> float:
    """The engine's check (Case): ``value`` if it is finite and in the closure of the field's
    range, else ValueError naming both."""
    return FIELDS[name].check(value, unit, closed=True)


def check_input(name: str, value: float, unit: str | None = None) -> float:
    """What a user gives (the CLIs): the field's range as it is (c_xo, c_yo exclude 0: a run
    on no friction is no study case)."""
    return FIELDS[name].check(value, unit)


def add_field_arguments(parser, names, defaults: Mapping[str, Any] | None = None,
                        required=(), notes: Mapping[str, str] | None = None) -> None:
    """One option per field of ``names`` on the argparse ``parser``: its flag ('--c-xo'), type,
    choices, the table's default (or ``defaults[name]``: None where the tool resolves it
    later), ``required`` ones, and the help 'description [unit], range' (``notes[name]``
    appended: what a tool does with other values). The ranges are checked where the values
    are used (Case, check_input, the graph's node tables), with one line naming the field."""
    defaults, notes = defaults or {}, notes or {}
    for name in names:
        f = FIELDS[name]
        kw: dict[str, Any] = {'help': f.help() + (f'; {notes[name]}' if name in notes else '')}
        if f.choices:
            kw['choices'] = f.choices
        else:
            kw['type'] = f.type
        if name in required:
            kw['required'] = True
        else:
            kw['default'] = defaults.get(name, f.default)
        parser.add_argument(f.flag, dest=name, **kw)
