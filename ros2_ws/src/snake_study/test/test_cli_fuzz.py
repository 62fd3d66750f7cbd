"""Property-based fuzzing of every CLI's arguments (hypothesis): random numbers, NaN, inf,
huge and negative values, junk text, wrong lengths. Never a traceback, never a hang (each case
bounded), never a non-finite number reported with status ok."""

from __future__ import annotations

import json
import math

import pytest
from _work_gate import integration_steps
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from snake_model.engine import case as case_module
from snake_model.engine.case import MAX_STEPS
from snake_study.cli import analyze, fronts, recover, statics
from snake_study.cli import report as report_cli
from snake_study.cli import simulate as simulate_cli
from snake_study.cli import sweep as sweep_cli

FUZZ = settings(max_examples=40, deadline=None, derandomize=True,
                suppress_health_check=[HealthCheck.function_scoped_fixture,
                                       HealthCheck.too_slow])

numbers = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
    st.sampled_from(["nan", "inf", "-inf", "1e308", "-1e308", "1e-300", "0", "-1", "1e-7",
                     "5", "0.5", "2", "1e3", "", "x", "1,2", "0x10", " 3 "]),
    st.integers(-10**12, 10**12).map(str),
)
junk = st.text(max_size=12)


def call(main, argv: list[str], capsys) -> tuple[int, str, str]:
    """Run one CLI case; its work is bounded by the engine's step limit (counted, no clock)."""
    with integration_steps() as work:
        try:
            code = main(argv)
        except SystemExit as exc:
            code = exc.code if isinstance(exc.code, int) else 2
    out, err = capsys.readouterr()
    assert work["steps"] <= MAX_STEPS, f"{argv} integrated {work['steps']} steps"
    assert "Traceback" not in err and "Traceback" not in out, (argv, err)
    if code == 2:
        assert len(err.strip().splitlines()) == 1, (argv, err)
    return code, out, err


def finite_figures_when_ok(obj: dict) -> None:
    if obj.get("status") == "ok":
        for k in ("speed", "efficiency", "E_total", "E_yaw", "E_pitch", "distance"):
            assert isinstance(obj[k], float) and math.isfinite(obj[k]), (k, obj[k])


@pytest.fixture
def small_budget(monkeypatch):
    """Accepted fuzz cases stay short: at most 3,000 steps each."""
    monkeypatch.setattr(case_module, "MAX_STEPS", 3000)


@FUZZ
@given(flags=st.dictionaries(
    st.sampled_from(["--alpha", "--omega", "--c-xo", "--c-yo", "--T", "--links", "--periods",
                     "--k-phi", "--steps-per-period"]), numbers, max_size=5),
    gait=st.sampled_from(["sidewinding", "sinus_lifting", "lateral_undulation", "crawl"]),
    reading=st.sampled_from(["joint", "motor", "x"]))
def test_fuzz_simulate(flags, gait, reading, capsys, small_budget):
    base = {"--alpha": "0.8", "--omega": "20", "--c-xo": "0.1", "--c-yo": "0.5",
            "--periods": "0.3"}
    argv = ["--gait", gait, "--energy-reading", reading, "--json"]
    for k, v in {**base, **flags}.items():
        argv.append(f"{k}={v}")
    code, out, _ = call(simulate_cli.main, argv, capsys)
    assert code in (0, 1, 2)
    if out:
        obj = json.loads(out, parse_constant=lambda c: pytest.fail(f"bare {c}"))
        finite_figures_when_ok(obj)
        assert code == 0 or obj["status"] != "ok"


@FUZZ
@given(phi=st.lists(numbers, min_size=0, max_size=8), mask=junk,
       mass=numbers, half=numbers)
def test_fuzz_statics(phi, mask, mass, half, capsys):
    argv = [f"--phi={','.join(phi)}", f"--grounded={mask}", f"--mass={mass}",
            f"--half-length={half}", "--json"]
    code, out, _ = call(statics.main, argv, capsys)
    assert code in (0, 2)
    if code == 0:
        json.loads(out, parse_constant=lambda c: pytest.fail(f"bare {c}"))


@FUZZ
@given(flags=st.dictionaries(
    st.sampled_from(["--samples", "--seed", "--links", "--periods", "--workers",
                     "--chunk-size", "--end-links", "--gaits", "--envs", "--energy-reading",
                     "--scheduler"]), st.one_of(numbers, junk), max_size=4),
    omega=st.tuples(numbers, numbers), alpha=st.tuples(numbers, numbers))
def test_fuzz_sweep(flags, omega, alpha, capsys, tmp_path_factory, monkeypatch):
    planned = []

    def fake_run_sweep(cases, *a, **k):
        for c in cases:  # every planned case is one the engine accepts
            case_module.Case(**{k: v for k, v in c.items() if k not in ("case_id", "env")})
        planned.append(len(cases))
        return {"total": len(cases), "skipped": 0, "done": 0, "errors": 0}

    monkeypatch.setattr(sweep_cli, "run_sweep", fake_run_sweep)
    out = tmp_path_factory.mktemp("sweep") / "t.csv"
    argv = ["--out", str(out), "--no-progress", "--samples", "3",
            f"--omega-range={omega[0]}", omega[1], f"--alpha-range={alpha[0]}", alpha[1]]
    for k, v in flags.items():
        argv.append(f"{k}={v}")
    code, _, _ = call(sweep_cli.main, argv, capsys)
    assert code in (0, 1, 2)
    assert code != 0 or planned


@FUZZ
@given(content=st.one_of(st.binary(max_size=600), st.text(max_size=600).map(str.encode),
                         st.lists(st.lists(junk, max_size=6), max_size=6).map(
                             lambda rows: "\n".join(",".join(r) for r in rows).encode())),
       as_json=st.booleans())
def test_fuzz_fronts_and_analyze_sweep_tables(content, as_json, capsys, tmp_path_factory):
    t = tmp_path_factory.mktemp("fronts") / "t.csv"
    t.write_bytes(content)
    argv = [str(t)] + (["--json"] if as_json else [])
    code, out, _ = call(fronts.main, argv, capsys)
    assert code in (0, 2)
    if code == 0 and as_json:
        json.loads(out, parse_constant=lambda c: pytest.fail(f"bare {c}"))
    code, _, _ = call(analyze.main, ["--sweep", *argv], capsys)
    assert code in (0, 2)


@FUZZ
@given(args=st.lists(st.one_of(junk, st.sampled_from(["--plot", "--json", "--out", "/proc",
                                                      "."])), min_size=1, max_size=4))
def test_fuzz_analyze_recover_report_paths(args, capsys, tmp_path_factory, monkeypatch):
    monkeypatch.chdir(tmp_path_factory.mktemp("paths"))
    for main in (analyze.main, recover.main):
        code, _, _ = call(main, args, capsys)
        assert code in (0, 2)
    code, _, _ = call(report_cli.main, [*args, "a", "b", "c"][:3], capsys)
    assert code == 2


@FUZZ
@given(flags=st.dictionaries(
    st.sampled_from(["--budget", "--seed", "--batch", "--links", "--periods", "--workers",
                     "--windows-max", "--method", "--gait", "--env", "--energy-reading",
                     "--scheduler", "--end-links"]), st.one_of(numbers, junk), max_size=4),
    omega=st.tuples(numbers, numbers), alpha=st.tuples(numbers, numbers),
    k_phi=st.tuples(numbers, numbers))
def test_fuzz_optimize(flags, omega, alpha, k_phi, capsys, tmp_path_factory, monkeypatch):
    """Optimize's every argument -- no traceback, one line for exit 2,
    nothing runs for a bad one; an accepted search is one the engine would run."""
    from snake_study.cli import optimize as opt_cli
    from snake_study.optimize import Search
    ran = []

    def fake_run_optimize(search, path, **k):
        assert isinstance(search, Search)
        lo, hi = search.omega_range
        case_module.Case("sidewinding", 0.5 * sum(search.alpha_range), lo, 0.1, 0.5)
        case_module.Case("sidewinding", 0.5 * sum(search.alpha_range), hi, 0.1, 0.5)
        ran.append(search)
        return {"total": search.budget, "skipped": 0, "done": 0, "errors": 0, "infeasible": 0}

    monkeypatch.setattr(opt_cli, "run_optimize", fake_run_optimize)
    monkeypatch.setattr(opt_cli, "_executor", lambda a: (None, lambda: None))
    out = tmp_path_factory.mktemp("opt") / "t.csv"
    argv = ["--out", str(out), "--gait", "sidewinding", "--env", "f", "--no-progress",
            f"--omega-range={omega[0]}", omega[1], f"--alpha-range={alpha[0]}", alpha[1],
            f"--k-phi-range={k_phi[0]}", k_phi[1]]
    for k, v in flags.items():
        argv.append(f"{k}={v}")
    code, _, _ = call(opt_cli.main, argv, capsys)
    assert code in (0, 1, 2)
    assert (code == 0) == bool(ran)


@FUZZ
@given(address=st.one_of(
    junk, st.sampled_from(["tcp://", "tcp://:::", "inproc://x", "tls://127.0.0.1:1",
                           "tcp://127.0.0.1:0", "tcp://127.0.0.1:65536", "tcp://[::1]:",
                           "tcp://host:-1", "tcp://a b:1", "tcp://127.0.0.1:8786/x"]),
    st.builds(lambda h, p: f"tcp://{h}:{p}", junk, st.integers(-10, 10**6))))
def test_fuzz_scheduler_address(address, capsys, tmp_path_factory, monkeypatch):
    """One check of the address for sweep and optimize: refused (exit 2, one line) or a
    well-formed tcp://HOST:PORT handed to Dask."""
    import re

    from snake_study.cli import optimize as opt_cli
    from snake_study.cli.common import Parser, check_scheduler
    p = Parser(prog="x")
    try:
        check_scheduler(p, address)
        ok = True
    except SystemExit as exc:
        ok = False
        assert exc.code == 2
    err = capsys.readouterr().err
    assert ok or (len(err.strip().splitlines()) == 1 and "--scheduler" in err), err
    if ok:
        m = re.fullmatch(r"tcp://(.+):(\d+)", address)
        assert m and 1 <= int(m.group(2)) <= 65535 and " " not in m.group(1)
    assert opt_cli.check_scheduler is check_scheduler and sweep_cli.check_scheduler is \
        check_scheduler  # one check, shared
