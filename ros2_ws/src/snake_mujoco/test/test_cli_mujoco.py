"""`simulate --engine mujoco`: the planar engine's summary fields and the 3D ones, the same
JSON keys first; bad 3D values are one error line and exit code 2."""

import json

import numpy as np
import pytest
from snake_study.cli import simulate

BASE = ["--gait", "sinus_lifting", "--alpha", "1.0", "--omega", "5", "--env", "f",
        "--periods", "0.3"]


def run(argv: list[str], capsys) -> tuple[int, str, str]:
    try:
        code = simulate.main(argv)
    except SystemExit as exc:
        code = exc.code
    out, err = capsys.readouterr()
    return code, out, err


def test_json_has_the_planar_fields_and_the_3d_ones(tmp_path, capsys) -> None:
    code, out, _ = run(BASE + ["--json"], capsys)
    assert code == 0
    planar_keys = list(json.loads(run(BASE + ["--json", "--engine", "planar"], capsys)[1]))
    out_file = tmp_path / "run.npz"
    code, out, _ = run(BASE + ["--json", "--engine", "mujoco", "--out", str(out_file)], capsys)
    assert code == 0
    s = json.loads(out)
    assert list(s)[:len(planar_keys)] == planar_keys
    for key in ("engine", "mujoco_version", "friction", "E_pitch_work", "p_rms_error",
                "clearance_min", "slip_rms", "lift_height", "transition", "dt"):
        assert key in s
    assert s["engine"] == "mujoco" and s["status"] == "ok"
    assert s["E_total"] == pytest.approx(s["E_yaw"] + s["E_pitch"])
    series = np.load(out_file)
    assert series["p"].shape == (s["steps"] + 1, 16)


def test_summary_and_coulomb(capsys) -> None:
    code, out, _ = run(BASE + ["--engine", "mujoco", "--friction", "coulomb"], capsys)
    assert code == 0 and "m/s" in out and "friction coulomb" in out and "clearance" in out


@pytest.mark.parametrize(("extra", "needle"), [
    (["--engine", "mujoco", "--dt", "0.5"], "dt must be in"),
    (["--engine", "mujoco", "--lift-height", "-1"], "lift_height must be in"),
    (["--engine", "mujoco", "--transition", "0"], "transition must be in"),
    (["--engine", "mujoco", "--timeconst", "nan"], "timeconst must be in"),
    (["--engine", "mujoco", "--friction", "coulomb", "--mu", "0.1", "-2"], "mu must be"),
    (["--dt", "0.001"], "--dt applies to --engine mujoco only"),
    (["--engine", "bullet"], "--engine"),
])
def test_bad_values_one_line_exit_2(extra: list[str], needle: str, capsys) -> None:
    code, _, err = run(BASE + extra, capsys)
    assert code == 2
    assert needle in err and len(err.strip().splitlines()) == 1
