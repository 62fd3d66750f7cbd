"""The node parameters of one run, built in one place for launcher.py and launch/snake.launch.py,
and checked against the nodes' own parameter tables before anything starts (no rclpy).

The run's work is bounded: at most MAX_STEPS control steps (periods 2 pi / omega / control
period), so a run with a huge ``periods`` or a tiny ``omega`` is refused up front.
"""

from __future__ import annotations

import math
import re
from pathlib import Path

from snake_gait_controller.gait_params import check_gait_values, gait_params
from snake_model.spec import run_time
from snake_ros_common.parameters import Param, ParameterError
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


def graph_params(gait: str, alpha: float, omega: float, c_xo: float, c_yo: float, T: float,
                 links: int, periods: float, control_period: float, mode: str,
                 bag_path: Path | str, summary_path: Path | str, storage: str,
                 k_phi: float = 0.0, lift_phase: float = 0.0,
                 lift_windows: int = 1, friction: str = 'viscous',
                 slip_speed: float | None = None, engine: str = 'planar') -> dict[str, dict]:
    """Parameters of each node for one run (bag_path '': no bag, nobody waits for the
    monitor). The grounding rule: the gait's criterion (direction test on for sidewinding),
    threshold k_phi (<= 0: the gait's), lifting-wave phase offset and windows per wave
    (lifting_patterns; 0 and 1: the paper's). The friction law (viscous, the paper's, or
    coulomb with its slip speed; None: the simulator's default) and the ``engine`` (planar, or
    mujoco: snake_mujoco's 3D model) go to the simulator."""
    duration = run_time(periods, omega) if omega > 0 else math.nan  # checked later
    common = {'links': int(links), 'control_period': float(control_period), 'mode': mode}
    recording = bool(str(bag_path))
    monitor = ',energy_monitor' if recording else ''
    return {
        'simulator': {**common, 'c_xo': float(c_xo), 'c_yo': float(c_yo),
                      'friction': friction, 'engine': engine,
                      **({} if slip_speed is None else
                         {'slip_speed': _number(slip_speed, float)}),
                      'wait_for': monitor.lstrip(',')},
        # sim time only where a node reads its clock: the free-run gait (a sim-time timer); the
        # energy monitor records /clock (raw) and reads no clock. In lockstep the gait is paced by
        # /sim/normal_forces and the torque node never reads a clock: every /clock subscriber
        # is one more delivery (and wake-up) per integration sub-step on the simulator's path.
        'gait': {**common, 'use_sim_time': mode == 'free_run',
                 'wait_for': 'simulator,torque' + monitor,
                 'gait': gait, 'alpha': float(alpha),
                 'omega': float(omega), 'T': float(T), 'duration': duration,
                 'k_phi': _number(k_phi, float), 'lift_phase': _number(lift_phase, float),
                 'lift_windows': _number(lift_windows, int)},
        'torque': {'links': int(links), 'use_sim_time': False,
                   'wait_for': 'simulator' + monitor},
        'energy_monitor': {'links': int(links), 'use_sim_time': False,
                           'bag_path': str(bag_path), 'storage': storage,
                           'duration': duration, 'control_period': float(control_period),
                           'mode': mode,
                           **({'summary_path': str(summary_path)} if summary_path else {})},
    }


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
    check_run(periods, gait['omega'], gait['control_period'])
    full = {p.name: p.default for p in gait_params()}
    full.update(gait)
    check_gait_values(full)
