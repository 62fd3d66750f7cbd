"""Param: allowed ranges, the one-line error that names the parameter."""

import math

import pytest
from snake_ros_common.parameters import Param, ParameterError, counts_param, robot_params


def test_allowed_text_and_checks() -> None:
    p = Param('alpha', 1.0, 'winding angle', 0.0, 16.0, lo_open=True, hi_open=True)
    assert p.allowed() == 'in (0, 16)'
    p.check(1)  # an int is a float here
    for bad in (0.0, 16.0, -1.0, math.nan, math.inf):
        with pytest.raises(ParameterError, match=r"parameter 'alpha' must be in \(0, 16\)"):
            p.check(bad)
    with pytest.raises(ParameterError, match="parameter 'alpha' must be a float"):
        p.check('x')


def test_integer_and_choice_parameters() -> None:
    n = Param('links', 16, 'links', 4, 64)
    n.check(4)
    for bad in (3, 65, True, 4.0):
        with pytest.raises(ParameterError, match="parameter 'links'"):
            n.check(bad)
    g = Param('mode', 'lockstep', 'mode', choices=('lockstep', 'free_run'))
    assert g.allowed() == "one of 'lockstep', 'free_run'"
    with pytest.raises(ParameterError, match="parameter 'mode' must be one of"):
        g.check('fast')


def test_descriptor_carries_the_closed_range() -> None:
    d = Param('c_xo', 0.1, 'friction', 0.0, 100.0).descriptor()
    assert d.floating_point_range[0].from_value == 0.0
    assert d.floating_point_range[0].to_value == 100.0
    assert 'friction (in [0, 100])' == d.description
    d = Param('links', 16, 'links', 4, 64, read_only=True).descriptor()
    assert d.read_only and d.integer_range[0].to_value == 64


def test_shared_tables() -> None:
    assert [p.name for p in robot_params()] == ['links', 'mass', 'half_length']
    assert all(p.read_only for p in robot_params())
    assert counts_param().name == 'counts_path'
