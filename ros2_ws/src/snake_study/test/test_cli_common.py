"""What the command-line tools share (cli/common.py): one-line errors, exit codes, paths,
number lists and strict JSON."""

import argparse
import json
import math
import os
import signal

import pytest
from snake_study.cli import common


def _parser():
    return common.Parser(prog="tool")


def test_parser_error_is_one_line_and_exit_2(capsys):
    with pytest.raises(SystemExit) as e:
        _parser().error("bad --out 'a\nb'")
    assert e.value.code == 2
    err = capsys.readouterr().err
    assert err == "tool: error: bad --out 'a\\nb'\n"


def test_one_line_escapes_every_unprintable_character():
    assert common.one_line("a\tb\rc\x1bd") == "a\\tb\\rc\\x1bd"
    assert common.one_line("plain text, é") == "plain text, é"


def test_float_list():
    assert common.float_list("0.1,-0.2,3") == [0.1, -0.2, 3.0]
    with pytest.raises(argparse.ArgumentTypeError, match="empty field"):
        common.float_list("1,,2")
    with pytest.raises(argparse.ArgumentTypeError, match="finite"):
        common.float_list("1,nan")
    with pytest.raises(argparse.ArgumentTypeError, match="comma-separated numbers"):
        common.float_list("one")


def test_strict_json_turns_non_finite_into_null():
    obj = {"a": math.nan, "b": [1.0, math.inf, {"c": -math.inf}], "d": (2.0, "x")}
    out = common.strict_json(obj)
    assert out == {"a": None, "b": [1.0, None, {"c": None}], "d": [2.0, "x"]}
    json.dumps(out, allow_nan=False)  # strict JSON


def test_run_checked_maps_errors_to_exit_codes(capsys):
    p = _parser()

    def bad():
        raise ValueError("alpha must be in (0, 2) rad; got 5")

    with pytest.raises(SystemExit) as e:
        common.run_checked(p, bad)
    assert e.value.code == 2
    assert capsys.readouterr().err == "tool: error: alpha must be in (0, 2) rad; got 5\n"

    def interrupted():
        raise KeyboardInterrupt

    assert common.run_checked(p, interrupted) == 128 + signal.SIGINT
    assert common.run_checked(p, lambda: 0) == 0


def test_run_hook(capsys):
    assert common.run_hook(_parser(), None) is None
    assert common.run_hook(_parser(), "math:sqrt") is math.sqrt
    for bad in ("math:nothing", "no_such_module_x:f", "math"):
        with pytest.raises(SystemExit):
            common.run_hook(_parser(), bad)
        assert "--run must name an importable MODULE:FUNC" in capsys.readouterr().err


def test_writable_file_and_folder(tmp_path, capsys):
    p = _parser()
    assert common.writable_file(p, "--out", str(tmp_path / "t.csv")) == tmp_path / "t.csv"
    assert common.writable_file(p, "--out", str(tmp_path / "new" / "t.csv"),
                                make_folders=True) == tmp_path / "new" / "t.csv"
    assert not (tmp_path / "new").exists()  # checked, not created
    with pytest.raises(SystemExit):
        common.writable_file(p, "--out", str(tmp_path))
    assert "--out must be a file path" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        common.writable_file(p, "--out", str(tmp_path / "missing" / "t.csv"))
    assert "does not exist" in capsys.readouterr().err
    assert common.writable_folder(p, "--figures", str(tmp_path / "f")).is_dir()
    if os.geteuid() != 0:  # root writes anywhere
        ro = tmp_path / "ro"
        ro.mkdir(mode=0o500)
        with pytest.raises(SystemExit):
            common.writable_folder(p, "--figures", str(ro))
        assert "cannot write into" in capsys.readouterr().err


def test_study_options_share_one_set_of_defaults():
    p = argparse.ArgumentParser()
    common.add_study_options(p, {"links": 16, "periods": 2.1, "end_links": "serpenoid"}, "hook")
    a = p.parse_args([])
    assert (a.links, a.periods, a.end_links, a.energy_reading) == (16, 2.1, "serpenoid", "joint")
    assert p.parse_args(["--energy-reading", "motor"]).energy_reading == "motor"
    with pytest.raises(SystemExit):
        p.parse_args(["--energy-reading", "bogus"])
