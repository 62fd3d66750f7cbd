"""The table of run and case fields (snake_model.fields) against the engine's own checks: a
Case refuses a value exactly outside each field's range (both ends, open or closed), with one
line naming the field and the range, and spec's older names read the same table."""

from __future__ import annotations

import dataclasses
import math

import pytest
from _range_edges import edges
from snake_model import fields, spec
from snake_model.engine.case import Case
from snake_model.fields import CASE, FIELDS, Field, Range, fields_of

BASE = dict(gait="sidewinding", alpha=1.0, omega=5.0, c_xo=0.1, c_yo=0.5)


def refused_by_case(name: str, value) -> bool:
    """Whether Case refuses ``value`` for ``name`` because of that field (another reason,
    such as the step budget, is not a refusal of the value)."""
    try:
        Case(**{**BASE, name: value})
    except ValueError as exc:
        return str(exc).startswith(f"{name} must be")
    return False


NUMERIC_CASE = [f for f in fields_of(CASE) if f.range is not None and f.name != "alpha"]


@pytest.mark.parametrize("f", NUMERIC_CASE, ids=lambda f: f.name)
def test_case_refuses_exactly_outside_each_range(f: Field) -> None:
    closure = f.range.closure()  # the engine takes the closure (c_xo = 0: frictionless checks)
    for value in edges(f.range, f.type):
        assert refused_by_case(f.name, value) == (value not in closure), (f.name, value)
    for bad in (math.nan, math.inf, -math.inf):
        assert refused_by_case(f.name, bad), (f.name, bad)


def test_the_refusal_is_one_line_naming_the_field_and_its_range() -> None:
    with pytest.raises(ValueError) as exc:
        Case(**{**BASE, "omega": 2e3})
    assert str(exc.value) == "omega must be > 0 and in [0.001, 1000] rad/s; got 2000.0"
    with pytest.raises(ValueError) as exc:
        Case(**{**BASE, "T": 0.01})
    assert str(exc.value) == "T must be > 0 and in [0.05, 64]; got 0.01"


@pytest.mark.parametrize("f", [f for f in fields_of(CASE) if f.choices], ids=lambda f: f.name)
def test_case_refuses_every_word_outside_the_choices(f: Field) -> None:
    for word in f.choices:
        assert not refused_by_case(f.name, word)
    assert refused_by_case(f.name, "nonsense")


def test_case_fields_are_the_table_case_fields_with_its_defaults() -> None:
    case = {x.name: x for x in dataclasses.fields(Case)}
    assert set(case) == {f.name for f in fields_of(CASE)}
    for f in fields_of(CASE):
        if case[f.name].default is not dataclasses.MISSING and f.name != "k_phi":  # None: gait's
            assert case[f.name].default == f.default, f.name


def test_spec_keeps_its_names_on_the_one_table() -> None:
    assert spec.RANGES is fields.RANGES and spec.OPEN_LOW is fields.OPEN_LOW
    for name, (lo, hi) in spec.RANGES.items():
        assert (FIELDS[name].range.lo, FIELDS[name].range.hi) == (lo, hi)
    assert spec.OPEN_LOW == {"c_xo", "c_yo"}
    with pytest.raises(ValueError, match=r"^c_xo must be in \(0, 100\] s/m; got 0"):
        spec.check_input("c_xo", 0.0, " s/m")
    assert spec.check_range("c_xo", 0.0) == 0.0  # the engine: closed


def test_ranges_and_their_text() -> None:
    r = Range(0.0, 2 * math.pi, hi_open=True)
    assert 0.0 in r and 2 * math.pi not in r and math.nextafter(2 * math.pi, 0) in r
    assert r.text() == "[0, 6.28319)" and Range(0.0, 1.0, lo_open=True).text() == "(0, 1]"
    assert math.nan not in Range(None, None) and "1" not in Range(None, None)
    assert FIELDS["omega"].help() == "bending angular frequency [rad/s], [0.001, 1000]"
    with pytest.raises(ValueError, match="unknown places"):
        Field("x", 1.0, "x", where={"nowhere"})
