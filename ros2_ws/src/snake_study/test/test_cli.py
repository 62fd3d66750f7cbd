"""simulate and statics command lines: JSON output, one-line errors with exit code 2."""

import json

import numpy as np
import pytest
from snake_study.cli import simulate, statics


def run(main, argv, capsys):
    try:
        code = main(argv)
    except SystemExit as exc:
        code = exc.code
    out, err = capsys.readouterr()
    return code, out, err


def test_simulate_json_and_npz(tmp_path, capsys):
    out_file = tmp_path / "run.npz"
    code, out, _ = run(simulate.main, ["--gait", "sidewinding", "--alpha", "1.0", "--omega", "20",
                                       "--env", "f", "--json", "--out", str(out_file)], capsys)
    assert code == 0
    s = json.loads(out)
    for key in ("speed", "efficiency", "E_total", "E_yaw", "E_pitch", "cm_start", "cm_end",
                "t_end", "steps", "infeasible_steps"):
        assert key in s
    series = np.load(out_file)
    assert series["q"].shape[1] == 18 and series["mask"].shape[1] == 16
    assert len(series["t"]) == s["steps"] + 1


def test_simulate_readable_summary_has_units(capsys):
    code, out, _ = run(simulate.main, ["--gait", "lateral_undulation", "--alpha", "0.5",
                                       "--omega", "20", "--c-xo", "0.1", "--c-yo", "0.3"], capsys)
    assert code == 0 and "m/s" in out and "m/J" in out and " J" in out


@pytest.mark.parametrize(
    ("argv", "needle"),
    [(["--alpha", "2.5"], "alpha must be in (0, 2)"),
     (["--omega", "0"], "omega must be > 0"),
     (["--c-xo", "-1", "--c-yo", "0.5"], "c_xo must be in (0, 100]"),
     (["--links", "80"], "links must be an integer in [4, 64]"),
     (["--gait", "crawl"], "--gait"),
     (["--alpha", "x"], "--alpha")],
)
def test_simulate_bad_input(argv, needle, capsys):
    base = {"--gait": "sidewinding", "--alpha": "1.0", "--omega": "5", "--c-xo": "0.1",
            "--c-yo": "0.5"}
    for flag, value in zip(argv[::2], argv[1::2], strict=True):
        base[flag] = value
    code, _, err = run(simulate.main, [x for kv in base.items() for x in kv], capsys)
    assert code == 2
    assert needle in err and len(err.strip().splitlines()) == 1


def test_statics_straight_body_by_hand(capsys):
    code, out, _ = run(statics.main, ["--phi", "0,0,0,0,0", "--grounded", "111111", "--json"],
                       capsys)
    assert code == 0
    s = json.loads(out)
    assert s["status"] == "solved"
    assert s["p"] == pytest.approx([5 / 16 * 9.81] * 6, rel=1e-12)
    assert s["tau_hat"] == pytest.approx([0.0] * 5, abs=1e-12)


def test_statics_infeasible_is_reported(capsys):
    code, out, _ = run(statics.main, ["--phi", "0,0,0,0,0", "--grounded", "111000", "--json"],
                       capsys)
    assert code == 0 and json.loads(out)["status"] == "infeasible"


@pytest.mark.parametrize(
    ("argv", "needle"),
    [(["--phi", "0,0,0", "--grounded", "11111"], "grounded must be 4 characters"),
     (["--phi", "0,2.0,0", "--grounded", "1111"], "phi"),
     (["--phi", "0,a,0", "--grounded", "1111"], "--phi")],
)
def test_statics_bad_input(argv, needle, capsys):
    code, _, err = run(statics.main, argv, capsys)
    assert code == 2 and needle in err and len(err.strip().splitlines()) == 1
