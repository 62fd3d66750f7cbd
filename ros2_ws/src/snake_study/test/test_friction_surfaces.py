"""The friction law on every study surface: --friction on simulate, sweep and optimize (one
error line naming the option and the laws, exit 2, before any work), the sweep table's column
(old tables read as viscous), the case ids of viscous tables kept."""

import json

import pytest
from snake_study.cli import optimize, simulate, sweep
from snake_study.sweep import case_id, plan
from snake_study.sweep_table import read_table


def run(main, argv, capsys):
    try:
        code = main(argv)
    except SystemExit as exc:
        code = exc.code
    out, err = capsys.readouterr()
    return code, out, err


SIM = ["--gait", "lateral_undulation", "--alpha", "0.5", "--omega", "20", "--env", "f"]


@pytest.mark.parametrize("main,argv", [
    (simulate.main, SIM),
    (sweep.main, ["--out", "t.csv", "--samples", "1"]),
    (optimize.main, ["--gait", "sidewinding", "--env", "f", "--out", "o.csv"]),
])
def test_a_bad_law_is_one_line_naming_the_option_and_the_laws(main, argv, capsys, tmp_path,
                                                              monkeypatch):
    monkeypatch.chdir(tmp_path)
    code, out, err = run(main, [*argv, "--friction", "dry"], capsys)
    assert code == 2 and out == ""
    assert err.count("\n") == 1 and "--friction" in err
    assert "'viscous'" in err and "'coulomb'" in err
    assert not list(tmp_path.iterdir())  # nothing written: refused before any work


@pytest.mark.parametrize("main,argv", [
    (simulate.main, [*SIM, "--friction", "coulomb"]),
    (sweep.main, ["--out", "t.csv", "--samples", "1", "--friction", "coulomb"]),
])
def test_a_bad_slip_speed_is_one_line_naming_it(main, argv, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    code, out, err = run(main, [*argv, "--slip-speed", "0"], capsys)
    assert code == 2 and err.count("\n") == 1 and "--slip_speed must be in" in err


def test_simulate_runs_coulomb_and_says_so(capsys):
    code, out, _ = run(simulate.main, [*SIM, "--friction", "coulomb", "--slip-speed", "1e-2",
                                       "--periods", "0.3", "--json"], capsys)
    s = json.loads(out)
    assert code == 0 and s["friction"] == "coulomb" and s["slip_speed"] == 1e-2
    assert s["status"] == "ok" and s["speed"] > 0
    code, out, _ = run(simulate.main, [*SIM, "--friction", "coulomb", "--slip-speed", "1e-2",
                                       "--periods", "0.3"], capsys)
    assert "coulomb (c_xo, c_yo)=(0.1, 0.5) (friction coefficient, 1)" in out


def test_viscous_cases_keep_their_ids_and_coulomb_cases_differ():
    old = plan(["sidewinding"], ["f"], [(5.0, 1.0)])[0]
    new = plan(["sidewinding"], ["f"], [(5.0, 1.0)], friction="coulomb", slip_speed=1e-3)[0]
    assert old["case_id"] == case_id({k: v for k, v in old.items() if k != "case_id"})
    assert "friction" not in old and new["friction"] == "coulomb"
    assert new["case_id"] != old["case_id"]


def test_sweep_writes_the_friction_column(tmp_path, capsys):
    out = tmp_path / "t.csv"
    code, _, err = run(sweep.main, ["--out", str(out), "--samples", "1", "--gaits",
                                    "lateral_undulation", "--envs", "f", "--omega-range", "20",
                                    "30", "--workers", "1", "--no-progress", "--friction",
                                    "coulomb", "--slip-speed", "1e-2"], capsys)
    assert code == 0, err
    rows = read_table(out)
    assert [r["friction"] for r in rows] == ["coulomb"] and rows[0]["status"] == "ok"
    assert float(rows[0]["slip_speed"]) == 1e-2


def test_a_table_from_before_the_column_reads_as_viscous(tmp_path):
    path = tmp_path / "old.csv"
    path.write_text("case_id,gait,env,c_xo,c_yo,status\nabc,sidewinding,f,0.1,0.5,ok\n")
    assert read_table(path)[0]["friction"] == "viscous"


def test_the_coulomb_report_compares_the_same_runs_and_halves_by_sample():
    from snake_study.coulomb_report import half, same_runs
    rows = [{"gait": g, "env": "a", "omega": w, "alpha": 0.5} for g in ("sidewinding",
                                                                       "sinus_lifting")
            for w in (1.0, 2.0, 3.0, 4.0)]
    kept = half(rows)
    assert sorted({r["omega"] for r in kept}) == [1.0, 3.0] and len(kept) == 4
    other = [dict(r, speed=1.0) for r in rows] + [{"gait": "sidewinding", "env": "b",
                                                  "omega": 1.0, "alpha": 0.5}]
    assert len(same_runs(other, kept)) == 4
