"""Hostile inputs and faults on the command-line tools: unbounded runs, overflow,
bad paths, corrupt tables, concurrent sweeps, Ctrl-C, SIGKILL, closed pipes. Every bad input
gets one error line naming the parameter, exit code 2, before any work."""

from __future__ import annotations

import contextlib
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from _work_gate import gate_env, integration_steps, wait_for_rows
from snake_study.cli import fronts, simulate, statics
from snake_study.cli import sweep as sweep_cli
from snake_study.sweep import table_lock

HERE = Path(__file__).resolve().parent
BASE = ["--gait", "sidewinding", "--alpha", "1.0", "--omega", "5", "--env", "f"]


def run(main, argv, capsys):
    """(exit code, stdout, stderr, RK4 steps integrated)."""
    with integration_steps() as work:
        try:
            code = main(argv)
        except SystemExit as exc:
            code = exc.code
    out, err = capsys.readouterr()
    return code, out, err, work["steps"]


def one_error(err: str, needle: str) -> bool:
    lines = err.strip().splitlines()
    return len(lines) == 1 and needle in lines[0] and "Traceback" not in err


@pytest.mark.parametrize(("argv", "needle"), [
    (["--omega=1e-300"], "omega must be > 0 and in [0.001, 1000]"),
    (["--periods=1e308"], "periods must be > 0 and in"),
    (["--omega", "0.001", "--periods", "1000", "--c-xo", "0.1", "--c-yo", "100"],
     "integration steps"),
    (["--omega=1e308"], "omega"),
    (["--c-xo=1e308", "--c-yo", "0.5"], "c_xo must be in (0, 100]"),
    (["--c-xo", "0.1", "--c-yo=1e308"], "c_yo must be in (0, 100]"),
    (["--c-xo=nan", "--c-yo", "0.5"], "c_xo"),
    (["--T=1e308"], "T must be > 0 and in [0.05, 64]"),
    (["--k-phi=inf"], "k_phi"),
    (["--steps-per-period", "100000000"], "steps_per_period"),
    (["--energy-reading", "shaft"], "--energy-reading"),
])
def test_simulate_unbounded_or_overflowing_input_refused_at_once(argv, needle, capsys):
    base = ["--gait", "sidewinding", "--alpha", "1.0", "--omega", "5", "--c-xo", "0.1",
            "--c-yo", "0.5"]
    if any(a.startswith("--c-") for a in argv):
        base = base[:6]
    code, out, err, steps = run(simulate.main, base + argv, capsys)
    assert code == 2 and one_error(err, needle), err
    assert out == "" and steps == 0  # refused before any integration


def test_t_message_names_t_not_an_empty_alpha_range(capsys):
    code, _, err, _ = run(simulate.main, BASE + ["--T=1e308"], capsys)
    assert code == 2 and "(0, 0)" not in err and "T must be" in err


@pytest.mark.parametrize(("out", "needle"), [
    ("missing/dir/run.npz", "does not exist"),
    ("/proc/run.npz", "cannot write"),
    ("run.txt", ".npz"),
    ("run1", ".npz"),
    ("adir.npz", "folder"),
])
def test_simulate_out_checked_before_the_run(out, needle, tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "adir.npz").mkdir()
    calls = []
    monkeypatch.setattr(simulate, "simulate", lambda *a, **k: calls.append(1))
    code, _, err, _ = run(simulate.main, BASE + ["--out", out], capsys)
    assert code == 2 and one_error(err, needle) and not calls


def test_simulate_out_writes_exactly_the_path_given(tmp_path, capsys):
    out = tmp_path / "run.npz"
    code, _, _, _ = run(simulate.main, BASE + ["--omega", "30", "--periods", "0.2", "--out",
                                               str(out)], capsys)
    assert code == 0 and out.is_file() and not (tmp_path / "run.npz.npz").exists()


def test_simulate_json_is_strict_and_carries_the_reading(capsys):
    code, out, _, _ = run(simulate.main, BASE + ["--omega", "30", "--periods", "0.2", "--json",
                                                 "--energy-reading", "motor"], capsys)
    s = json.loads(out, parse_constant=lambda c: pytest.fail(f"bare {c} in --json"))
    assert code == 0 and s["energy_reading"] == "motor" and s["status"] == "ok"
    assert {"E_yaw_work", "E_yaw_heat", "E_pitch_heat", "E_pitch_ratio"} <= set(s)


@pytest.mark.parametrize(("argv", "needle"), [
    (["--phi", "0.1,,0.1", "--grounded", "1111"], "empty field"),
    (["--phi", "0.1,nan,0.1", "--grounded", "1111"], "finite"),
    (["--phi", "0,0,0", "--grounded", "1111", "--mass=1e308"], "mass must be > 0 and in"),
    (["--phi", "0,0,0", "--grounded", "1111", "--half-length=-1"], "half_length"),
])
def test_statics_bad_numbers(argv, needle, capsys):
    code, _, err, _ = run(statics.main, argv, capsys)
    assert code == 2 and one_error(err, needle), err


# --- sweep ---

def sweep_argv(tmp_path: Path, *extra: str) -> list[str]:
    return ["--out", str(tmp_path / "t.csv"), "--samples", "2", "--envs", "a", "--gaits",
            "sidewinding", "--workers", "1", "--no-progress", *extra]


@pytest.mark.parametrize(("extra", "needle"), [
    (["--omega-range", "1e-7", "2e-7"], "--omega-range"),
    (["--periods", "1e308"], "--periods"),
    (["--samples", "10000000000"], "--samples"),
    (["--energy-reading", "x"], "--energy-reading"),
])
def test_sweep_unbounded_input_refused_before_any_run(extra, needle, tmp_path, capsys):
    code, _, err, steps = run(sweep_cli.main, sweep_argv(tmp_path, *extra), capsys)
    assert code == 2 and one_error(err, needle) and steps == 0
    assert not (tmp_path / "t.csv").exists()  # no case ran, in this process or a worker


def test_sweep_case_over_the_step_budget_refused_before_any_run(tmp_path, capsys):
    argv = sweep_argv(tmp_path, "--omega-range", "0.001", "0.002", "--periods", "1000",
                      "--envs", "h")
    code, _, err, _ = run(sweep_cli.main, argv, capsys)
    assert code == 2 and one_error(err, "integration steps")
    assert not (tmp_path / "t.csv").exists()


def test_sweep_out_folder_or_read_only(tmp_path, capsys):
    code, _, err, _ = run(sweep_cli.main, ["--out", str(tmp_path), "--samples", "1"], capsys)
    assert code == 2 and one_error(err, "folder")
    code, _, err, _ = run(sweep_cli.main, ["--out", "/proc/t.csv", "--samples", "1"], capsys)
    assert code == 2 and one_error(err, "cannot write")


@pytest.mark.parametrize("content", [
    b"case_id,gait\n1,sidewinding\n2,sidewinding,extra\n3,sidewinding\n",
    b"case_id,gait\n1,side\xff\xfewinding\n",
    b"\x00\x01random bytes\xff\n",
])
def test_sweep_on_a_corrupt_table(content, tmp_path, capsys):
    (tmp_path / "t.csv").write_bytes(content)
    code, _, err, _ = run(sweep_cli.main, sweep_argv(tmp_path, "--run", "_fake_sim:fake_run"),
                          capsys)
    assert code == 2 and one_error(err, "t.csv"), err
    assert (tmp_path / "t.csv").read_bytes() == content  # left as it was


def test_second_sweep_on_a_table_gets_a_clear_error(tmp_path, capsys):
    with table_lock(tmp_path / "t.csv"):
        code, _, err, _ = run(sweep_cli.main,
                              sweep_argv(tmp_path, "--run", "_fake_sim:fake_run"), capsys)
    assert code == 1 and one_error(err, "another sweep")
    assert str(os.getpid()) in err
    code, _, _, _ = run(sweep_cli.main, sweep_argv(tmp_path, "--run", "_fake_sim:fake_run"),
                        capsys)
    assert code == 0  # the lock goes with its holder


def _sweep_process(tmp_path: Path, *extra: str) -> subprocess.Popen:
    """A sweep whose first GATE cases finish and whose others wait at the gate until the
    test signals it (_work_gate): it is still running when the test acts."""
    env = {**os.environ, "PYTHONPATH": f"{HERE}{os.pathsep}{os.environ.get('PYTHONPATH', '')}",
           **gate_env(tmp_path / "gate", GATE)}
    cmd = [sys.executable, "-m", "snake_study.cli.sweep", "--out",
           str(tmp_path / "t.csv"), "--samples", "400", "--workers", "2", "--chunk-size", "1",
           "--no-progress", "--run", "_fake_sim:gated_run", *extra]
    # SIGINT as a terminal leaves it (a test run from a background job inherits it ignored)
    return subprocess.Popen(cmd, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))


def _children(pid: int) -> list[int]:
    out = []
    for d in Path("/proc").iterdir():
        if d.name.isdigit():
            try:
                if int((d / "stat").read_text().rsplit(")", 1)[1].split()[1]) == pid:
                    out.append(int(d.name))
            except (OSError, IndexError, ValueError):
                pass
    return out


GATE = 4


def test_ctrl_c_on_a_sweep_exits_130_without_traceback(tmp_path):
    proc = _sweep_process(tmp_path)
    wait_for_rows(tmp_path / "t.csv", GATE, proc)
    kids = _children(proc.pid)
    proc.send_signal(signal.SIGINT)
    for k in kids:  # a terminal's Ctrl-C reaches the whole foreground group
        with contextlib.suppress(ProcessLookupError):  # already stopped by the sweep
            os.kill(k, signal.SIGINT)
    _, err = proc.communicate(timeout=30)
    assert proc.returncode == 130 and b"Traceback" not in err, err.decode()
    assert b"interrupted" in err
    assert not _still_running(kids)


def _still_running(kids: list[int], limit_s: float = 60.0) -> list[int]:
    """The kids still running once all are gone or limit_s (a hang guard) has passed."""
    deadline = time.monotonic() + limit_s
    while time.monotonic() < deadline and any(_running(k) for k in kids):
        time.sleep(0.05)
    return [k for k in kids if _running(k)]


def _running(pid: int) -> bool:
    try:
        return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:
        return False


def test_sweep_workers_die_with_a_killed_sweep(tmp_path):
    proc = _sweep_process(tmp_path)
    wait_for_rows(tmp_path / "t.csv", GATE, proc)
    kids = _children(proc.pid)
    assert kids
    proc.kill()
    proc.wait(timeout=10)
    alive = _still_running(kids)
    for k in alive:
        with contextlib.suppress(ProcessLookupError):
            os.kill(k, signal.SIGKILL)
    assert not alive


# --- fronts ---

@pytest.mark.parametrize(("content", "needle"), [
    (os.urandom(2000), "t.csv"),
    (b"a,b,c\n1,2,3\n", "no gait"),
    (b"", "empty"),
    (b"case_id,gait,env,c_xo,c_yo,status,speed,efficiency,E_pitch,E_total,omega,alpha\n",
     "no rows"),
    (b"case_id,gait,env,c_xo,c_yo,status,speed,efficiency,E_pitch,E_total,omega,alpha\n"
     b"1,sidewinding,a,x,0.1,ok,1,1,0,1,1,1\n", "c_xo and c_yo must be numbers"),
    # an unknown gait, a case counted twice
    (b"case_id,gait,env,c_xo,c_yo,status,speed,efficiency,E_pitch,E_total,omega,alpha\n"
     b"1,flying,a,0.1,0.1,ok,1,1,0,1,1,1\n", "gait must be one of"),
    (b"case_id,gait,env,c_xo,c_yo,status,speed,efficiency,E_pitch,E_total,omega,alpha\n"
     b"7,sidewinding,a,0.1,0.1,ok,1,1,0,1,1,1\n7,sidewinding,a,0.1,0.1,ok,1,1,0,1,1,1\n",
     "line 3: case_id 7 already on line 2"),
])
def test_fronts_on_foreign_or_broken_tables(content, needle, tmp_path, capsys):
    (tmp_path / "t.csv").write_bytes(content)
    code, out, err, _ = run(fronts.main, [str(tmp_path / "t.csv")], capsys)
    assert code == 2 and one_error(err, needle), err
    assert out == ""


def test_fronts_on_a_cut_off_table_leaves_out_the_torn_row(tmp_path, capsys):
    from test_fronts import hand_rows, table

    t = table(tmp_path / "t.csv", hand_rows())
    data = t.read_bytes()
    t.write_bytes(data[:-7])  # killed mid-row
    code, out, err, _ = run(fronts.main, [str(t)], capsys)
    assert code == 0 and "torn last row" in err and "most efficient" in out


def test_fronts_plots_into_a_read_only_place(tmp_path, capsys):
    from test_fronts import hand_rows, table

    t = table(tmp_path / "t.csv", hand_rows())
    code, _, err, _ = run(fronts.main, [str(t), "--plots", "/proc/figs"], capsys)
    assert code == 2 and one_error(err, "--plots")


@pytest.mark.parametrize("tool", ["fronts", "analyze"])
def test_piping_into_head_is_quiet(tool, tmp_path):
    from test_fronts import hand_rows, table

    t = table(tmp_path / "t.csv", hand_rows() * 40)
    args = [str(t)] if tool == "fronts" else ["--sweep", str(t), "--json"]
    cmd = (f"{sys.executable} -m snake_study.cli.{tool} {' '.join(args)} | head -c 10"
           " >/dev/null; exit ${PIPESTATUS[0]}")
    proc = subprocess.run(["bash", "-c", cmd], capture_output=True, timeout=120)
    assert b"Traceback" not in proc.stderr and b"BrokenPipe" not in proc.stderr, proc.stderr
    assert proc.returncode in (0, 141)
