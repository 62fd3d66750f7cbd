"""optimize as a hostile but fair user tries it: the sweep's discipline --
workers that die with it, Ctrl-C 130 without a traceback, one lock for the whole search, every
error one line with exit 2 before any work (or 1 at run time), a resumed table that must match
the search it was started with, tables that cannot fake a hypervolume, one check of the
scheduler address."""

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
from snake_study.cli import optimize as opt_cli
from snake_study.sweep import table_lock
from test_cli_hostile import _children, _running, one_error, run

HERE = Path(__file__).resolve().parent
FAKE = ["--run", "_fake_opt:fake_evaluate"]


def argv(tmp_path: Path, *extra: str) -> list[str]:
    return ["--out", str(tmp_path / "t.csv"), "--gait", "sidewinding", "--env", "f",
            "--method", "random", "--budget", "12", "--batch", "4", "--workers", "1",
            "--no-progress", *FAKE, *extra]


@pytest.mark.parametrize(("extra", "needle"), [
    (["--seed", "4294967296"], "--seed must be an integer in [0, 4294967295]"),
    (["--seed=-1"], "--seed must be an integer in [0, 4294967295]"),
    (["--budget", "1000000000"], "--budget must be an integer in [1, 100000]"),
    (["--batch", "0"], "--batch must be an integer in [1, 1000]"),
    (["--omega-range", "1e-300", "1e-299"], "--omega-range must satisfy 0.001 <= LO < HI <= 1000"),
    (["--omega-range", "1", "1e308"], "--omega-range"),
    (["--k-phi-range", "1e-9", "0.5"], "--k-phi-range must satisfy 0.001 <= LO"),
    (["--periods", "1e308"], "--periods must be > 0 and in"),
    (["--workers", "100000"], "--workers must be an integer in [1, 1024]"),
    (["--scheduler", "tcp://:::"], "--scheduler must be an address tcp://HOST:PORT"),
    (["--scheduler", "tcp://"], "--scheduler must be an address tcp://HOST:PORT"),
    (["--scheduler", "inproc://x"], "--scheduler must be an address tcp://HOST:PORT"),
    (["--scheduler", "tls://127.0.0.1:1"], "--scheduler must be an address tcp://HOST:PORT"),
    (["--scheduler", "tcp://127.0.0.1:0"], "(port in [1, 65535])"),
    (["--scheduler", "tcp://127.0.0.1:70000"], "(port in [1, 65535])"),
])
def test_bad_input_is_one_line_and_exit_2_before_any_work(extra, needle, tmp_path, capsys):
    code, out, err, _ = run(opt_cli.main, argv(tmp_path, *extra), capsys)
    assert code == 2 and one_error(err, needle), err
    assert not (tmp_path / "t.csv").exists()


def test_a_missing_sampler_package_is_one_line(tmp_path, capsys, monkeypatch):
    import importlib.util
    real = importlib.util.find_spec
    monkeypatch.setattr(importlib.util, "find_spec",
                        lambda name, *a: None if name == "pymoo" else real(name, *a))
    code, _, err, _ = run(opt_cli.main, [*argv(tmp_path), "--method", "pymoo"], capsys)
    assert code == 2 and one_error(err, "--method pymoo needs the Python package 'pymoo'")


def test_a_read_only_out_is_one_line(tmp_path, capsys):
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o555)
    try:
        if os.access(ro, os.W_OK) and os.geteuid() == 0:  # root writes anyway: use /proc
            out = "/proc/snake-optimize/t.csv"
        else:
            out = str(ro / "t.csv")
        code, _, err, _ = run(opt_cli.main, [*argv(tmp_path), "--out", out], capsys)
    finally:
        ro.chmod(0o755)
    assert code == 2 and one_error(err, "--out"), err


def test_a_second_optimizer_on_one_table_is_one_line(tmp_path, capsys):
    with table_lock(tmp_path / "t.csv"):
        code, _, err, _ = run(opt_cli.main, argv(tmp_path), capsys)
    assert code == 1 and one_error(err, "another sweep"), err
    code, out, _, _ = run(opt_cli.main, argv(tmp_path), capsys)
    assert code == 0 and "12 cases" in out


@pytest.mark.parametrize("extra", [
    ["--omega-range", "0.1", "10"], ["--alpha-range", "0.1", "1.0"], ["--periods", "3"],
    ["--energy-reading", "motor"], ["--links", "12", "--alpha-range", "0.1", "0.7"],
    ["--batch", "3"],
])
def test_a_resumed_table_must_match_its_search(extra, tmp_path, capsys):
    """Resuming with other ranges, reading, periods ... appended silently."""
    assert run(opt_cli.main, argv(tmp_path), capsys)[0] == 0
    before = (tmp_path / "t.csv").read_bytes()
    code, _, err, _ = run(opt_cli.main, [*argv(tmp_path), *extra, "--budget", "20"], capsys)
    assert code == 2 and one_error(err, "holds another search"), err
    assert (tmp_path / "t.csv").read_bytes() == before
    code, out, _, _ = run(opt_cli.main, [*argv(tmp_path), "--budget", "16"], capsys)
    assert code == 0 and "12 already done" in out  # the same search resumes


def test_an_implausible_table_value_is_no_result() -> None:
    """A table value 1e308 gave a hypervolume of 96946."""
    import numpy as np
    from snake_study.hypervolume import hypervolume, log_points
    from snake_study.optimize import objectives
    assert objectives({"status": "ok", "speed": "1e308", "efficiency": "0.1"}) is None
    assert objectives({"status": "ok", "speed": "0.1", "efficiency": "0.5"}) is not None
    pts = log_points(np.array([0.1, 1e308]), np.array([0.5, 0.5]))
    assert pts.shape == (1, 2)
    assert hypervolume(pts, (-2.0, -1.0)) == pytest.approx(1.0 * (np.log10(0.5) + 1.0))


def _optimize_process(tmp_path: Path) -> subprocess.Popen:
    env = {**os.environ, "PYTHONPATH": f"{HERE}{os.pathsep}{os.environ.get('PYTHONPATH', '')}"}
    cmd = [sys.executable, "-m", "snake_study.cli.optimize", "--out", str(tmp_path / "t.csv"),
           "--gait", "sidewinding", "--env", "f", "--method", "random", "--budget", "4000",
           "--batch", "4", "--workers", "2", "--no-progress", "--run", "_fake_opt:slow_evaluate"]
    return subprocess.Popen(cmd, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))


def _wait_rows(path: Path) -> None:
    t0 = time.monotonic()
    while time.monotonic() - t0 < 120:  # a bound on a hang, not a timed assert
        if path.exists() and path.read_text().count("\n") > 3:
            return
        time.sleep(0.05)
    pytest.fail("optimize wrote no rows")


@pytest.mark.parametrize("sig", [signal.SIGKILL, signal.SIGTERM])
def test_optimize_workers_die_with_it(sig, tmp_path):
    proc = _optimize_process(tmp_path)
    _wait_rows(tmp_path / "t.csv")
    kids = _children(proc.pid)
    assert kids
    proc.send_signal(sig)
    proc.wait(timeout=30)
    t0 = time.monotonic()
    while time.monotonic() - t0 < 30 and any(_running(k) for k in kids):
        time.sleep(0.05)
    alive = [k for k in kids if _running(k)]
    for k in alive:
        with contextlib.suppress(ProcessLookupError):
            os.kill(k, signal.SIGKILL)
    assert not alive


def test_ctrl_c_on_optimize_exits_130_without_traceback(tmp_path):
    proc = _optimize_process(tmp_path)
    _wait_rows(tmp_path / "t.csv")
    kids = _children(proc.pid)
    proc.send_signal(signal.SIGINT)
    for k in kids:  # a terminal's Ctrl-C reaches the whole foreground group
        with contextlib.suppress(ProcessLookupError):
            os.kill(k, signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130 and b"Traceback" not in err, err.decode()
    assert err.decode().strip().splitlines()[-1].startswith("optimize: interrupted")
    rows = (tmp_path / "t.csv").read_text().strip().splitlines()
    assert len(rows) > 3 and json.loads((tmp_path / "t.csv.search.json").read_text())


def test_no_scheduler_at_the_address_is_one_line(tmp_path, capsys):
    pytest.importorskip("distributed")
    import socket
    with socket.socket() as s:  # a free port: nobody listens there
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    code, _, err, _ = run(opt_cli.main, [*argv(tmp_path), "--scheduler",
                                         f"tcp://127.0.0.1:{port}"], capsys)
    assert code == 1 and one_error(err, "cannot connect to the Dask scheduler"), err
