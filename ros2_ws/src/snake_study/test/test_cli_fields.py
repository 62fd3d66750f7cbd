"""The offline tools' options against the table of run and case fields (snake_model.fields):
`simulate`'s and `statics`' options refuse exactly outside the field's range (both ends, open
or closed), with one line naming the field and exit 2; `sweep`'s shared options likewise; the
help of each option says its unit and range."""

from __future__ import annotations

import pytest
from _range_edges import edges
from snake_model.fields import CLI, FIELDS, fields_of
from snake_study.cli import simulate, statics, sweep

BASE = ["--gait", "sidewinding", "--alpha", "1.0", "--omega", "5", "--c-xo", "0.1",
        "--c-yo", "0.5"]


def _refused(name: str, action, capsys) -> bool:
    """Whether ``action`` ends in the parser's one-line error naming field ``name`` (another
    refusal, a step budget say, is not one of the value)."""
    try:
        action()
    except SystemExit as exc:
        err = capsys.readouterr().err
        assert exc.code == 2 and len(err.strip().splitlines()) == 1, err
        return f": error: {name} must be" in err or f": error: --{name}" in err
    except ValueError as exc:  # Case, after the parser's own checks
        return str(exc).startswith(f"{name} must be")
    capsys.readouterr()
    return False


SIMULATE = [f for f in fields_of(CLI) if f.range is not None and f.range.hi is not None
            and f.name not in ("mass", "half_length")]


@pytest.mark.parametrize("f", SIMULATE, ids=lambda f: f.name)
def test_simulate_refuses_exactly_outside_the_table_range(f, capsys) -> None:
    parser = simulate.build_parser()

    def refuses(value) -> bool:
        args = parser.parse_args([*BASE, f"{f.flag}={value!r}"])
        return _refused(f.name, lambda: simulate.case_from_args(parser, args), capsys)
    assert [v for v in edges(f.range, f.type) if refuses(v) != (v not in f.range)] == []


@pytest.mark.parametrize("name", ["mass", "half_length"])
def test_statics_refuses_exactly_outside_the_table_range(name, capsys) -> None:
    f = FIELDS[name]

    def refuses(value) -> bool:
        argv = ["--phi", "0,0,0", "--grounded", "1111", "--json", f"{f.flag}={value!r}"]
        return _refused(name, lambda: statics.main(argv), capsys)
    assert [v for v in edges(f.range, f.type) if refuses(v) != (v not in f.range)] == []


@pytest.mark.parametrize("name", ["links", "periods"])
def test_sweep_refuses_exactly_outside_the_table_range(name, capsys, tmp_path) -> None:
    f = FIELDS[name]
    parser = sweep.build_parser()

    def refuses(value) -> bool:
        a = parser.parse_args(["--out", str(tmp_path / "t.csv"), f"{f.flag}={value!r}"])
        return _refused(name, lambda: sweep._validate(parser, a), capsys)
    assert [v for v in edges(f.range, f.type) if refuses(v) != (v not in f.range)] == []


def test_each_option_help_names_its_unit_and_range() -> None:
    text = " ".join(simulate.build_parser().format_help().split())
    assert "bending angular frequency [rad/s], [0.001, 1000]" in text
    assert "normal friction coefficient (coulomb: mu_y, no unit) [s/m], (0, 100]" in text
    assert "winding angle alpha [rad], (0, links/(4T))" in text
    assert "number of links n, [4, 64]" in text


def test_integrator_implicit_is_for_coulomb_only(capsys) -> None:
    """--integrator implicit with the viscous law is one line and exit 2; with Coulomb it
    runs, and at a slip speed explicit RK4 could not afford, it reports the same speed as
    RK4 at the default to the regularisation's and the step's speed errors (docs/model.md:
    2e-4 and, at 1024 steps a period, 3e-4)."""
    base = ["--gait", "sidewinding", "--alpha", "1", "--omega", "5", "--env", "f",
            "--periods", "0.5", "--json"]
    with pytest.raises(SystemExit) as info:
        simulate.main([*base, "--integrator", "implicit"])
    assert info.value.code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err == ["simulate: error: --integrator implicit is for --friction coulomb only"]
    import json
    assert simulate.main([*base, "--friction", "coulomb"]) == 0
    rk4 = json.loads(capsys.readouterr().out)
    assert simulate.main([*base, "--friction", "coulomb", "--integrator", "implicit",
                          "--slip-speed", "1e-6", "--steps-per-period", "1024"]) == 0
    implicit = json.loads(capsys.readouterr().out)
    assert implicit["integrator"] == "implicit" and implicit["slip_speed"] == 1e-6
    assert implicit["speed"] == pytest.approx(rk4["speed"], rel=2e-3)
