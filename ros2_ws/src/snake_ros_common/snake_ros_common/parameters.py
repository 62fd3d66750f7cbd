"""Node parameters: one table per node, declared with ranges, checked at start-up and on set.

A :class:`Param` carries its default, description and allowed values; :func:`declare_parameters`
declares a table on a node (the closed range goes into the ParameterDescriptor, so tools show it)
and refuses invalid run-time values with the same one-line message as at start-up. rclpy is
imported only to declare, so the launcher checks its arguments against the same tables.

The run and case fields (snake_model.fields) become Params by :func:`field_params`: a node's
table lists them by name beside its own tuning parameters, which only that node has.
"""

from __future__ import annotations

import math

from snake_model.fields import FIELDS


class ParameterError(ValueError):
    """An invalid parameter value; the message names the parameter and its allowed values."""


class Param:
    """One node parameter: default, description and allowed values.

    ``lo``/``hi`` bound numbers (closed unless ``lo_open``/``hi_open``), ``choices`` strings.
    The closed range goes into the ParameterDescriptor (FloatingPointRange / IntegerRange), so
    tools show it; open ends and choices are enforced by :meth:`check`.
    """

    def __init__(self, name: str, default, description: str, lo=None, hi=None,
                 lo_open: bool = False, hi_open: bool = False, choices: tuple = (),
                 read_only: bool = False) -> None:
        self.name, self.default, self.description = name, default, description
        self.lo, self.hi, self.lo_open, self.hi_open = lo, hi, lo_open, hi_open
        self.choices, self.read_only = tuple(choices), read_only

    def allowed(self) -> str:
        if self.choices:
            return 'one of ' + ', '.join(repr(c) for c in self.choices)
        if self.lo is None and self.hi is None:
            return f'a {type(self.default).__name__}'
        left = '(' if self.lo_open else '['
        right = ')' if self.hi_open else ']'
        lo = '-inf' if self.lo is None else f'{self.lo:g}'
        hi = 'inf' if self.hi is None else f'{self.hi:g}'
        return f'in {left}{lo}, {hi}{right}'

    def check(self, value) -> None:
        """Raise ParameterError unless value is allowed."""
        want = type(self.default)
        if want is float and isinstance(value, int) and not isinstance(value, bool):
            value = float(value)
        if not isinstance(value, want) or (want is int and isinstance(value, bool)):
            raise ParameterError(
                f"parameter '{self.name}' must be a {want.__name__} {self.allowed()}; "
                f"got {value!r}")
        if self.choices and value not in self.choices:
            raise ParameterError(f"parameter '{self.name}' must be {self.allowed()}; "
                                 f"got {value!r}")
        if want in (int, float):
            bad = (not math.isfinite(value)
                   or (self.lo is not None and (value < self.lo
                                                or (self.lo_open and value == self.lo)))
                   or (self.hi is not None and (value > self.hi
                                                or (self.hi_open and value == self.hi))))
            if bad:
                raise ParameterError(f"parameter '{self.name}' must be {self.allowed()}; "
                                     f"got {value!r}")

    def descriptor(self):
        from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor

        text = f'{self.description} ({self.allowed()})'
        d = ParameterDescriptor(description=text, read_only=self.read_only)
        if isinstance(self.default, float) and self.lo is not None and self.hi is not None:
            d.floating_point_range = [FloatingPointRange(
                from_value=float(self.lo), to_value=float(self.hi), step=0.0)]
        elif (isinstance(self.default, int) and not isinstance(self.default, bool)
              and self.lo is not None and self.hi is not None):
            d.integer_range = [IntegerRange(from_value=int(self.lo), to_value=int(self.hi),
                                            step=1)]
        return d


def declare_parameters(node, params: list[Param], cross_check=None) -> dict:
    """Declare ``params`` on ``node``; return {name: value}.

    Raises ParameterError (naming the parameter and its range) on an invalid override; then
    installs an on-set-parameters callback that refuses invalid run-time values with the same
    message. ``cross_check(values) -> None`` may raise ParameterError for relations between
    parameters (e.g. alpha < links/(4T)); it sees the values as they would be after the set.
    """
    from rcl_interfaces.msg import SetParametersResult
    from rclpy.exceptions import ParameterException

    table = {p.name: p for p in params}
    values = {}
    for p in params:
        try:
            values[p.name] = node.declare_parameter(p.name, p.default, p.descriptor()).value
        except ParameterException as exc:  # out of the descriptor's range, wrong type
            raise ParameterError(f"parameter '{p.name}' must be a {type(p.default).__name__} "
                                 f"{p.allowed()} ({exc})") from None
        table[p.name].check(values[p.name])
    if cross_check is not None:
        cross_check(dict(values))

    def on_set(changes):
        candidate = dict(values)
        try:
            for change in changes:
                spec = table.get(change.name)
                if spec is None:
                    continue
                spec.check(change.value)
                candidate[change.name] = (float(change.value)
                                          if isinstance(spec.default, float) else change.value)
            if cross_check is not None:
                cross_check(candidate)
        except ParameterError as exc:
            node.get_logger().warning(f'refused: {exc}')
            return SetParametersResult(successful=False, reason=str(exc))
        values.update(candidate)
        return SetParametersResult(successful=True)

    node.add_on_set_parameters_callback(on_set)
    return values


COUNTS_PARAM_DOC = ("JSON file written on shutdown (also on SIGINT/SIGTERM) with the number of "
                    "messages this node published per topic; '': none")


def counts_param() -> Param:
    """The ``counts_path`` parameter every node declares."""
    return Param('counts_path', '', COUNTS_PARAM_DOC, read_only=True)


def field_params(node: str, names) -> list[Param]:
    """The Params of the table's fields ``names`` as ``node`` declares them (snake_model.fields:
    default, range or choices, description with its unit and note, read-only). KeyError for a
    name that is no field, ValueError for a field that does not apply to ``node``."""
    out = []
    for name in names:
        f = FIELDS[name]
        if node not in f.where:
            raise ValueError(f"field {name!r} does not apply to node {node!r}")
        use = f.node_use(node)
        unit = f' [{f.unit}]' if f.unit else ''
        text = f.description + unit + (f'; {use.note}' if use.note else '')
        r = use.range
        out.append(Param(name, f.type(use.default), text,
                         *((r.lo, r.hi) if r is not None else (None, None)),
                         lo_open=bool(r and r.lo_open), hi_open=bool(r and r.hi_open),
                         choices=use.choices, read_only=f.read_only))
    return out


def robot_params(node: str = 'simulator') -> list[Param]:
    """links, mass and half_length: the robot of Table I, declared alike by every node that
    builds a robot (the simulator and the torque node)."""
    return field_params(node, ('links', 'mass', 'half_length'))
