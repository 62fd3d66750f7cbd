"""The optimiser runner: table format, infeasible patterns, resume after SIGKILL, determinism,
and the CLI's checks (against the fake in _fake_opt, plus a few real evaluations)."""

import concurrent.futures as cf
import csv
import math
import os
import signal
import subprocess
import sys
from pathlib import Path

import pytest
from _fake_opt import fake_evaluate
from _work_gate import gate_env, integration_steps, wait_for_rows
from snake_study.cli import optimize as cli
from snake_study.optimize import (
    METHODS,
    Search,
    Variable,
    evaluate,
    objectives,
    run_optimize,
)
from snake_study.sweep import INPUT_COLUMNS, OUTPUT_COLUMNS, read_table

HERE = Path(__file__).resolve().parent
PKG = HERE.parent


def _search(method="optuna", search="sidewinding", budget=30, seed=0):
    return Search(search, "f", 0.1, 0.5, method=method, budget=budget, seed=seed, batch=6)


def _run(tmp_path, name, **kw):
    out = tmp_path / name
    with cf.ThreadPoolExecutor(2) as ex:
        stats = run_optimize(_search(**kw), out, executor=ex, run=fake_evaluate, progress=False)
    return out, stats


def _by_trial(path):
    rows = read_table(path)
    return sorted(rows, key=lambda r: int(r["trial"]))


def test_variables_decode_in_range():
    assert Variable("omega", 0.01, 50.0, "log").decode(0.0) == pytest.approx(0.01)
    assert Variable("omega", 0.01, 50.0, "log").decode(1.0) == pytest.approx(50.0)
    assert Variable("w", 1, 2, "int").decode(0.49) == 1
    assert Variable("w", 1, 2, "int").decode(1.0) == 2
    assert Variable("d", 0, 1, "bool").decode(0.7) is True
    assert Variable("a", 0.01, 1.4).decode(0.5) == pytest.approx(0.705)


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("search", ["sidewinding", "pattern"])
def test_same_seed_same_table(tmp_path, method, search):
    a, st = _run(tmp_path, "a.csv", method=method, search=search)
    b, _ = _run(tmp_path, "b.csv", method=method, search=search)
    c, _ = _run(tmp_path, "c.csv", method=method, search=search, seed=1)
    assert st["total"] == st["done"] == 30 and st["skipped"] == 0
    ra, rb, rc = _by_trial(a), _by_trial(b), _by_trial(c)
    assert [int(r["trial"]) for r in ra] == list(range(30))
    assert ra == rb
    assert [r["case_id"] for r in ra] != [r["case_id"] for r in rc]


def test_table_has_the_sweep_columns_and_the_pattern(tmp_path):
    out, _ = _run(tmp_path, "p.csv", search="sinus_lifting", budget=6)
    with open(out, newline="") as f:
        header = next(csv.reader(f))
    assert header[:len(INPUT_COLUMNS) + len(OUTPUT_COLUMNS)] == [*INPUT_COLUMNS, *OUTPUT_COLUMNS]
    for col in ("pattern", "k_phi", "phase", "windows", "method", "seed", "trial"):
        assert col in header
    rows = read_table(out)
    assert {r["pattern"] for r in rows} == {"paper"}
    assert {float(r["k_phi"]) for r in rows} == {0.92}
    fam, _ = _run(tmp_path, "fam.csv", search="pattern", budget=12)
    assert "family" in {r["pattern"] for r in read_table(fam)}


def test_infeasible_patterns_are_rows_and_the_search_goes_on(tmp_path):
    out, st = _run(tmp_path, "inf.csv", search="pattern", budget=30, method="optuna")
    rows = read_table(out)
    bad = [r for r in rows if r["status"] == "infeasible"]
    assert st["infeasible"] == len(bad) > 0 and len(rows) == 30
    assert all(objectives(r) is None for r in bad)
    assert any(objectives(r) is not None for r in rows)


def test_real_infeasible_pattern_is_reported_without_simulating():
    with integration_steps() as work:
        out = evaluate("sidewinding", 1.0, 5.0, 0.1, 0.5, k_phi=0.3, phase=1.0, windows=1)
    assert work["steps"] == 0  # a pre-screen, not a simulation
    assert out["status"] == "infeasible"
    assert "fewer than 3 grounded links" in out["error"] and 0 <= out["infeasible_psi"] < 7


def test_real_paper_case_through_evaluate():
    out = evaluate("sidewinding", 1.0, 5.0, 0.1, 0.5, k_phi=1.0, periods=0.3)
    assert out["status"] == "ok" and out["speed"] > 0 and out["phase"] == 0.0


def test_real_search_rows(tmp_path):
    search = Search("pattern", "f", 0.1, 0.5, method="random", budget=4, seed=3, batch=2,
                    omega_range=(4.0, 6.0), fixed={"periods": 0.3})
    with cf.ThreadPoolExecutor(1) as ex:
        st = run_optimize(search, tmp_path / "r.csv", executor=ex, progress=False)
    rows = read_table(tmp_path / "r.csv")
    assert len(rows) == 4 and st["errors"] == 0
    assert {r["status"] for r in rows} <= {"ok", "infeasible"}


def test_kill_midway_then_resume(tmp_path):
    budget, gate = 60, 20  # 20 trials pass the gate (5 batches of 4), the rest wait there
    out = tmp_path / "k.csv"
    args = ["--out", str(out), "--gait", "pattern", "--env", "f", "--budget", str(budget),
            "--batch", "4", "--workers", "2", "--no-progress", "--run",
            "_fake_opt:gated_evaluate"]
    code = f"import sys; from snake_study.cli.optimize import main; main({args!r})"
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(HERE), str(PKG), *sys.path]),
           **gate_env(tmp_path / "gate", gate)}
    proc = subprocess.Popen([sys.executable, "-c", code], env=env, start_new_session=True)
    try:
        wait_for_rows(out, gate, proc)
    finally:
        os.killpg(proc.pid, signal.SIGKILL)  # the search and its pool workers, mid-run
        proc.wait()
    n_before = len(read_table(out))
    assert n_before == gate
    assert cli.main([*args[:-2], "--run", "_fake_opt:fake_evaluate"]) == 0
    resumed = _by_trial(out)
    ref = tmp_path / "ref.csv"
    assert cli.main([*[str(ref) if a == str(out) else a for a in args[:-2]],
                     "--run", "_fake_opt:fake_evaluate"]) == 0
    ids = [r["case_id"] for r in resumed]
    assert len(ids) == len(set(ids)) == budget  # no duplicate, none lost
    assert resumed == _by_trial(ref)  # and the rows a run without the kill writes
    with open(out, newline="") as f:
        rd = csv.reader(f)
        width = len(next(rd))
        assert all(len(r) == width for r in rd)


def test_another_search_in_the_table_is_refused(tmp_path, capsys):
    out, _ = _run(tmp_path, "x.csv", budget=6)
    with pytest.raises(SystemExit) as exc:
        cli.main(["--out", str(out), "--gait", "sidewinding", "--env", "f", "--method",
                  "pymoo", "--budget", "6", "--run", "_fake_opt:fake_evaluate"])
    assert exc.value.code == 2
    assert "holds another search" in capsys.readouterr().err


@pytest.mark.parametrize("args,name", [
    (["--gait", "crawl"], "--gait"),
    (["--gait", "sidewinding,crawl"], "--gait"),
    (["--env", "f,z"], "--env"),
    (["--gait", "sidewinding,sinus_lifting"], "--out"),
    (["--env", "z"], "--env"),
    (["--method", "grid"], "--method"),
    (["--budget", "0"], "--budget"),
    (["--batch", "0"], "--batch"),
    (["--links", "3"], "--links"),
    (["--periods", "-1"], "--periods"),
    (["--end-links", "none"], "--end-links"),
    (["--omega-range", "5", "1"], "--omega-range"),
    (["--alpha-range", "0.1", "2.5"], "--alpha-range"),
    (["--k-phi-range", "0.5", "1.5"], "--k-phi-range"),
    (["--windows-max", "7"], "--windows-max"),
    (["--workers", "0"], "--workers"),
    (["--scheduler", "localhost"], "--scheduler"),
])
def test_cli_bad_values(tmp_path, capsys, args, name):
    base = {"--out": str(tmp_path / "t.csv"), "--gait": "sidewinding", "--env": "f"}
    argv = [x for k, v in base.items() if k not in args for x in (k, v)] + args
    with pytest.raises(SystemExit) as exc:
        cli.main(argv)
    err = capsys.readouterr().err.strip().splitlines()
    assert exc.value.code == 2 and len(err) == 1 and name in err[0]
    assert not (tmp_path / "t.csv").exists()  # before any work


def test_objectives_of_rows():
    assert objectives({"status": "ok", "speed": "0.1", "efficiency": "0.01"}) == (-1.0, -2.0)
    assert objectives({"status": "infeasible", "speed": "0.1", "efficiency": "0.01"}) is None
    assert objectives({"status": "ok", "speed": "", "efficiency": "0.01"}) is None
    assert objectives({"status": "ok", "speed": "0", "efficiency": "0.01"}) is None
    assert math.isclose(objectives({"status": "ok", "speed": "2", "efficiency": "1"})[0],
                        math.log10(2))


def test_pattern_k_phi_reaches_the_top_of_its_range(tmp_path):
    out, _ = _run(tmp_path, "k.csv", method="random", search="pattern", budget=60)
    k = [float(r["k_phi"]) for r in read_table(out)]
    assert all(0.5 <= v <= 1.0 for v in k)
    assert 0 < sum(v == 1.0 for v in k) < 30  # the clipped share: the paper's SW threshold


def test_several_searches_into_a_folder(tmp_path):
    out = tmp_path / "all"
    assert cli.main(["--out", str(out), "--gait", "sidewinding,pattern", "--env", "f,h",
                     "--budget", "6", "--batch", "3", "--workers", "1", "--no-progress",
                     "--run", "_fake_opt:fake_evaluate"]) == 0
    names = sorted(p.name for p in out.glob("*.csv"))  # beside them: the tables' locks
    assert names == ["pattern-f-optuna-0.csv", "pattern-h-optuna-0.csv",
                     "sidewinding-f-optuna-0.csv", "sidewinding-h-optuna-0.csv"]
    assert all(len(read_table(out / n)) == 6 for n in names)
    assert {r["env"] for r in read_table(out / "pattern-h-optuna-0.csv")} == {"h"}


def test_variables_encode_inverts_decode():
    for v in (Variable("omega", 0.01, 50.0, "log"), Variable("a", 0.01, 1.4)):
        for u in (0.0, 0.3, 1.0):
            assert v.encode(v.decode(u)) == pytest.approx(u)
    w, d = Variable("w", 1, 2, "int"), Variable("d", 0, 1, "bool")
    assert [w.encode(1), w.encode(2)] == [0.25, 0.75]  # the middles of the cells
    assert [w.decode(w.encode(k)) for k in (1, 2)] == [1, 2]
    assert [d.decode(d.encode(b)) for b in (False, True)] == [False, True]


def test_hybrid_refines_the_ends_and_the_largest_gaps_of_the_front():
    from snake_study.samplers import HybridSampler
    search = Search("sidewinding", "f", 0.1, 0.5, method="hybrid", budget=8, seed=0, batch=4)
    smp = HybridSampler(search, refine=4)
    omega, alpha = search.variables

    def unit(ps):
        return [(round(omega.encode(p["omega"]), 9), round(alpha.encode(p["alpha"]), 9))
                for p in ps]

    assert len(smp.ask(4)) == 4  # before the last 4 trials: MOTPE's
    # hand-made front, log (speed, efficiency): (0, 2), (1, 1), (3, 0); one dominated point
    # and one infeasible case, which are no front neighbours
    us = [(0.0, 0.5), (0.5, 0.5), (1.0, 0.5), (0.2, 0.2)]
    params = [{"omega": omega.decode(a), "alpha": alpha.decode(b)} for a, b in us]
    smp.tell(params, [(0.0, 2.0), (1.0, 1.0), (3.0, 0.0), None])
    got = smp.ask(4)
    # the ends +- 0.02 in omega (the steps off the cube dropped), then the gaps by area:
    # (1,1)-(3,0) has 2 * 1, (0,2)-(1,1) 1 * 1
    assert unit(got) == [(0.02, 0.5), (0.98, 0.5), (0.75, 0.5), (0.25, 0.5)]
    smp.tell(got, [None] * 4)  # the front is unchanged
    got = smp.ask(4)  # the next variable: alpha
    assert unit(got) == [(0.0, 0.52), (0.0, 0.48), (1.0, 0.52), (1.0, 0.48)]
    smp.tell(got, [None] * 4)
    got = unit(smp.ask(4))  # back to omega, the step halved; the gaps are done: MOTPE
    assert got[:2] == [(0.01, 0.5), (0.99, 0.5)]
    assert not {(0.75, 0.5), (0.25, 0.5)} & set(got[2:])
