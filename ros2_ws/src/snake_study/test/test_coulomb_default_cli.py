"""The Coulomb default on the study surfaces: a Coulomb sweep row names its integrator and
steps per period (the converged default where none is given), and a table resumed with
another integrator or other steps is refused (one error line, exit 2, no row added)."""

from snake_study.cli import simulate, sweep
from snake_study.sweep_table import read_table

ARGS = ["--samples", "1", "--gaits", "lateral_undulation", "--envs", "f", "--omega-range",
        "20", "30", "--periods", "0.2", "--workers", "1", "--no-progress", "--friction",
        "coulomb"]


def run(argv, capsys):
    try:
        code = sweep.main(argv)
    except SystemExit as exc:
        code = exc.code
    out, err = capsys.readouterr()
    return code, out, err


def test_a_coulomb_row_records_the_default_integrator_and_a_resume_with_others_is_refused(
        tmp_path, capsys):
    out = tmp_path / "c.csv"
    code, _, err = run(["--out", str(out), *ARGS], capsys)
    assert code == 0, err
    (row,) = read_table(out)
    assert (row["friction"], row["integrator"], row["steps_per_period"]) == \
        ("coulomb", "set-valued", "2048")
    assert row["status"] == "ok"
    for other in (["--integrator", "rk4"], ["--integrator", "implicit"]):
        code, _, err = run(["--out", str(out), *ARGS, *other], capsys)
        assert code == 2 and err.count("\n") == 1 and "integrated by set-valued" in err, err
    assert len(read_table(out)) == 1
    code, outs, err = run(["--out", str(out), *ARGS], capsys)  # the same settings resume
    assert code == 0 and "1 already done" in outs, err


def test_a_coulomb_table_from_before_the_integrator_column_is_rk4s(tmp_path, capsys):
    out = tmp_path / "old.csv"
    out.write_text("case_id,gait,env,c_xo,c_yo,friction,slip_speed,status\n"
                   "abc,lateral_undulation,f,0.1,0.5,coulomb,0.001,ok\n")
    code, _, err = run(["--out", str(out), *ARGS], capsys)
    assert code == 2 and "integrated by rk4 at 128" in err, err


def test_simulate_names_the_integrator_of_a_coulomb_run(capsys):
    argv = ["--gait", "lateral_undulation", "--alpha", "0.5", "--omega", "20", "--env", "f",
            "--periods", "0.2", "--friction", "coulomb"]
    assert simulate.main(argv) == 0
    assert "integrator  set-valued, T/2048\n" in capsys.readouterr().out + "\n"
    assert simulate.main([*argv, "--integrator", "rk4", "--slip-speed", "1e-2"]) == 0
    assert "integrator  rk4, steps at most T/128, slip speed 0.01 m/s" in capsys.readouterr().out
    assert simulate.main(argv[:-2]) == 0
    assert "integrator" not in capsys.readouterr().out  # the viscous law: RK4, as always
