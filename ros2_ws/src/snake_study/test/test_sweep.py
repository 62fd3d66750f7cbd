"""Sampling, plans and the resumable sweep runner, against the fakes in _fake_sim."""

import concurrent.futures as cf
import csv
import hashlib
import json
import os
import re
import signal
import subprocess
import sys
from pathlib import Path

import pytest
from snake_study import sweep as sw
from snake_study.cli import sweep as cli

HERE = Path(__file__).resolve().parent
PKG = HERE.parent
if str(HERE) not in sys.path:  # --import-mode=importlib: make _fake_sim importable (and pickleable)
    sys.path.insert(0, str(HERE))
from _fake_sim import extra_key_run, fake_run, flaky_run  # noqa: E402
from _work_gate import gate_env, wait_for_rows  # noqa: E402


def small_plan(n=6, seed=1, gaits=sw.GAITS, envs=("a", "h")):
    return sw.plan(gaits, envs, sw.sample_cases(n, seed))


def rows_of(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def by_id(path):
    return sorted((dict(r) for r in rows_of(path)), key=lambda r: r["case_id"])


# ---------------------------------------------------------------- sampling and plan


def test_sample_cases_reproducible_and_in_range():
    a = sw.sample_cases(500, 7)
    assert a == sw.sample_cases(500, 7)
    assert a != sw.sample_cases(500, 8)
    assert len(a) == 500
    w = [x for x, _ in a]
    al = [y for _, y in a]
    assert 0.01 <= min(w) and max(w) <= 50 and max(w) > 40 and min(w) < 5
    assert 0.01 <= min(al) and max(al) <= 1.4
    assert all(isinstance(x, float) for pair in a for x in pair)


def test_sample_cases_log_and_grid():
    lg = sw.sample_cases(2000, 0, omega_range=(0.01, 50), omega_log=True)
    below_1 = sum(w < 1 for w, _ in lg) / len(lg)
    assert 0.45 < below_1 < 0.65                   # log-uniform: ~54% below 1 rad/s
    g = sw.sample_cases(100, 0, grid=True)
    assert len(g) == 100 and len(set(g)) == 100
    assert min(g) == (0.01, 0.01) and max(g) == (50.0, 1.4)
    assert len(sw.sample_cases(1500, 0, grid=True)) == 39**2


@pytest.mark.parametrize("kw", [{"n": 0}, {"omega_range": (5, 1)}, {"alpha_range": (0, 1)}])
def test_sample_cases_rejects(kw):
    args = {"n": 3, "seed": 0, **kw}
    with pytest.raises(ValueError):
        sw.sample_cases(**args)


def test_plan_ids_stable_unique():
    cases = small_plan()
    assert len(cases) == 3 * 2 * 6
    assert len({c["case_id"] for c in cases}) == len(cases)
    c = cases[0]
    inputs = {k: v for k, v in c.items() if k != "case_id"}
    text = json.dumps(inputs, sort_keys=True, separators=(",", ":"))
    assert c["case_id"] == hashlib.sha1(text.encode()).hexdigest()[:16]
    assert (c["c_xo"], c["c_yo"], c["T"], c["links"]) == (0.01, 0.03, 2.0, 16)
    assert small_plan() == cases
    other = sw.plan(["sidewinding"], ["a"], [(c["omega"], c["alpha"])], periods=3.0)
    assert other[0]["case_id"] not in {x["case_id"] for x in cases}
    with pytest.raises(ValueError):
        sw.plan(["crawl"], ["a"], [(1.0, 1.0)])


# ---------------------------------------------------------------- runner


def test_sweep_rows_full_precision(tmp_path):
    cases = small_plan()
    out = tmp_path / "t.csv"
    with cf.ProcessPoolExecutor(2) as ex:
        st = sw.run_sweep(cases, out, executor=ex, run=fake_run, progress=False)
    assert st == {"total": 36, "skipped": 0, "done": 36, "errors": 0}
    rows = {r["case_id"]: r for r in rows_of(out)}
    assert set(rows) == {c["case_id"] for c in cases}
    c = cases[5]
    ref = fake_run(**{k: v for k, v in c.items() if k not in ("case_id", "env")})
    r = rows[c["case_id"]]
    assert float(r["speed"]) == ref["speed"] and float(r["efficiency"]) == ref["efficiency"]
    assert float(r["cm_end_y"]) == ref["cm_end"][1] and r["cm_start_x"] == "0.0"
    assert r["env"] == c["env"] and float(r["omega"]) == c["omega"] and r["steps"] == "210"
    # second call: everything already there
    st = sw.run_sweep(cases, out, workers=1, run=fake_run, progress=False)
    assert st["skipped"] == 36 and st["done"] == 0 and len(rows_of(out)) == 36


def test_raising_run_gives_error_rows_and_continues(tmp_path):
    cases = small_plan(10)
    out = tmp_path / "t.csv"
    st = sw.run_sweep(cases, out, workers=2, run=flaky_run, progress=False, chunk_size=3)
    rows = rows_of(out)
    bad = [r for r in rows if float(r["alpha"]) > 1.0]
    assert bad and st["errors"] == len(bad) and st["done"] == len(cases)
    for r in bad:
        assert r["status"] == "error" and r["speed"] == ""
        assert r["error"] == "RuntimeError: solver diverged\\nat step 3"
    assert all(r["status"] == "ok" for r in rows if float(r["alpha"]) <= 1.0)
    assert len(Path(out).read_text().splitlines()) == len(cases) + 1   # one line per row


def test_new_output_key_grows_header(tmp_path):
    cases = small_plan(3)
    out = tmp_path / "t.csv"
    sw.run_sweep(cases, out, workers=1, run=extra_key_run, progress=False, chunk_size=1)
    rows = rows_of(out)
    assert len(rows) == len(cases)
    for r in rows:
        assert r["n_grounded"] == ("4" if r["gait"] == "sidewinding" else "")


def _check_exactly_once(out, cases):
    ids = [r["case_id"] for r in rows_of(out)]
    assert sorted(ids) == sorted(c["case_id"] for c in cases)   # no duplicate, none lost
    with open(out, newline="") as f:
        rd = csv.reader(f)
        width = len(next(rd))
        assert all(len(r) == width for r in rd)


def test_kill_midway_then_resume(tmp_path):
    cases = small_plan(40, gaits=["sidewinding"], envs=["a", "b"])
    # 7 kinematics groups (each the case in env a and in env b) pass the gate; the rest wait
    groups = {sw.kinematics_key(c) for c in cases}
    assert len(cases) == 2 * len(groups)
    gate = 7
    out = tmp_path / "t.csv"
    code = (
        "import sys; from _fake_sim import gated_run\n"
        "from snake_study import sweep\n"
        "cases = sweep.plan(['sidewinding'], ['a', 'b'], sweep.sample_cases(40, 1))\n"
        f"sweep.run_sweep(cases, {str(out)!r}, workers=2, run=gated_run, chunk_size=1,"
        " progress=False)\n"
    )
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(HERE), str(PKG), *sys.path]),
           **gate_env(tmp_path / "gate", gate)}
    proc = subprocess.Popen([sys.executable, "-c", code], env=env, start_new_session=True)
    try:
        wait_for_rows(out, 2 * gate, proc)
    finally:
        os.killpg(proc.pid, signal.SIGKILL)   # the sweep and its pool workers, mid-run
        proc.wait()
    n_before = len(rows_of(out))
    assert n_before == 2 * gate
    st = sw.run_sweep(cases, out, workers=2, run=fake_run, progress=False)
    assert st["skipped"] == n_before and st["done"] == len(cases) - n_before
    _check_exactly_once(out, cases)


def test_truncated_last_line_dropped(tmp_path):
    cases = small_plan(5)
    out = tmp_path / "t.csv"
    sw.run_sweep(cases[:10], out, workers=1, run=fake_run, progress=False)
    full = out.read_bytes()
    last = full.rstrip(b"\n").rsplit(b"\n", 1)[1]
    out.write_bytes(full[: len(full) - len(last) - 1] + last[: len(last) // 2])  # torn row
    st = sw.run_sweep(cases, out, workers=1, run=fake_run, progress=False)
    assert st["skipped"] == 9 and st["done"] == len(cases) - 9
    _check_exactly_once(out, cases)
    # a torn header (killed before the first row landed) is rewritten
    out.write_bytes(b"case_id,ga")
    sw.run_sweep(cases[:2], out, workers=1, run=fake_run, progress=False)
    _check_exactly_once(out, cases[:2])


def test_progress_bar_counts_to_the_total(tmp_path, capsys):
    """Progress is plain tqdm: a count of the cases done, ending at the total."""
    sw.run_sweep(small_plan(2), tmp_path / "t.csv", workers=1, run=fake_run, progress=True,
                 chunk_size=1, progress_interval=0.0)
    err = capsys.readouterr().err.replace("\r", "\n").strip().splitlines()
    assert err and all(re.match(r"sweep: +\d+%\|.*\| \d+/12 ", s) for s in err)
    assert "| 12/12 " in err[-1]


def test_scheduler_without_dask(monkeypatch, tmp_path):
    monkeypatch.setitem(sys.modules, "distributed", None)
    with pytest.raises(RuntimeError, match="install the 'dask' extra"):
        sw.run_sweep(small_plan(1), tmp_path / "t.csv", scheduler="tcp://127.0.0.1:1",
                     run=fake_run, progress=False)


def test_dask_matches_local_processes(tmp_path, monkeypatch):
    distributed = pytest.importorskip("distributed")
    monkeypatch.setenv("PYTHONPATH", os.pathsep.join([str(HERE), str(PKG), *sys.path]))
    cases = small_plan(8)
    local = tmp_path / "local.csv"
    sw.run_sweep(cases, local, workers=2, run=fake_run, progress=False, chunk_size=2)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster:
        dask = tmp_path / "dask.csv"
        sw.run_sweep(cases, dask, scheduler=cluster.scheduler_address, run=fake_run,
                     progress=False, chunk_size=3)
    assert by_id(dask) == by_id(local)
    assert len(by_id(local)) == len(cases)


def test_real_engine_same_table_on_dask_and_local_processes(tmp_path, monkeypatch):
    """The real, batched engine: the same seed gives the same table through Dask."""
    distributed = pytest.importorskip("distributed")
    monkeypatch.setenv("PYTHONPATH", os.pathsep.join([str(HERE), str(PKG), *sys.path]))
    samples = sw.sample_cases(3, seed=5, omega_range=(20.0, 40.0), alpha_range=(0.3, 1.2))
    cases = sw.plan(["sidewinding", "lateral_undulation"], ["a", "h"], samples, periods=0.5)
    local = tmp_path / "local.csv"
    sw.run_sweep(cases, local, workers=2, progress=False)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster:
        dask = tmp_path / "dask.csv"
        sw.run_sweep(cases, dask, scheduler=cluster.scheduler_address, progress=False,
                     chunk_size=2)
    rows = by_id(local)
    assert by_id(dask) == rows and len(rows) == len(cases)
    assert all(r["status"] == "ok" and float(r["speed"]) > 0 for r in rows)


# ---------------------------------------------------------------- CLI


@pytest.mark.parametrize(
    "args, name",
    [
        (["--samples", "0"], "--samples"),
        (["--omega-range", "5", "1"], "--omega-range"),
        (["--alpha-range", "0.1", "2.5"], "--alpha-range"),
        (["--envs", "a,z"], "--envs"),
        (["--gaits", "crawl"], "--gaits"),
        (["--workers", "0"], "--workers"),
        (["--end-links", "loose"], "--end-links"),
        (["--scheduler", "localhost:8786"], "--scheduler"),
        (["--periods", "-1"], "--periods"),
    ],
)
def test_cli_bad_values(tmp_path, capsys, args, name):
    with pytest.raises(SystemExit) as e:
        cli.main(["--out", str(tmp_path / "t.csv"), *args])
    assert e.value.code == 2
    err = capsys.readouterr().err.strip().splitlines()[-1]
    assert name in err and "must" in err


def test_cli_runs_and_resumes(tmp_path, capsys):
    out = tmp_path / "t.csv"
    argv = ["--out", str(out), "--samples", "4", "--envs", "a,b", "--gaits", "sidewinding",
            "sinus_lifting", "--workers", "2", "--no-progress", "--run", "_fake_sim:fake_run"]
    assert cli.main(argv) == 0
    assert len(rows_of(out)) == 16
    assert cli.main(argv) == 0
    assert "16 already done" in capsys.readouterr().out
    assert len(rows_of(out)) == 16


def test_chunks_keep_groups_whole_and_start_with_the_longest_runs():
    cases = small_plan(12, envs=("a", "c", "h"))  # 36 kinematics groups of 3 environments
    chunks = sw._chunks(cases, 7)
    assert sorted(c["case_id"] for ch in chunks for c in ch) == sorted(c["case_id"] for c in cases)
    keys = [{sw.kinematics_key(c) for c in ch} for ch in chunks]
    assert all(not (a & b) for i, a in enumerate(keys) for b in keys[i + 1:])  # never split
    assert all(len(ch) <= 7 for ch in chunks)
    durations = [c["periods"] / c["omega"] for ch in chunks for c in ch]
    assert durations == sorted(durations, reverse=True)  # lowest omega (longest run) first
