"""The optimisation report from fake tables: reference points, hypervolume table, patterns."""

import concurrent.futures as cf
import math

import numpy as np
import pytest
from _fake_opt import fake_evaluate
from snake_study import optimize_plots as plots
from snake_study import optimize_report as rep
from snake_study import optimize_tables as tab
from snake_study.hypervolume import hypervolume, log_points
from snake_study.optimize import Search, run_optimize
from snake_study.pareto import pareto_front
from snake_study.sweep import read_table


@pytest.fixture(scope="module")
def tables(tmp_path_factory):
    d = tmp_path_factory.mktemp("opt")
    runs = [("sidewinding", "random", 60, 0), ("sidewinding", "optuna", 20, 0),
            ("sidewinding", "optuna", 20, 1), ("sinus_lifting", "random", 40, 0),
            ("pattern", "optuna", 30, 0)]
    paths = []
    with cf.ThreadPoolExecutor(1) as ex:
        for search, method, budget, seed in runs:
            p = d / f"{search}-{method}-{seed}.csv"
            run_optimize(Search(search, "f", 0.1, 0.5, method=method, budget=budget, seed=seed,
                                batch=5), p, executor=ex, run=fake_evaluate, progress=False)
            paths.append(p)
    return d, paths


def _front(path, n=None):
    rows = sorted(read_table(path), key=lambda r: int(r["trial"]))[:n]
    ok = [r for r in rows if r["status"] == "ok"]
    s = np.array([float(r["speed"]) for r in ok])
    e = np.array([float(r["efficiency"]) for r in ok])
    i = pareto_front(s, e)
    return log_points(s[i], e[i])


def test_reference_point_is_below_the_random_fronts(tables):
    _, paths = tables
    rows = tab.load(paths)
    (ref, src), = tab.reference_points(rows).values()
    pts = np.concatenate([_front(paths[0]), _front(paths[3])])
    assert src == "random fronts"
    assert ref == pytest.approx(tuple(pts.min(axis=0) - 0.1))


def test_hypervolume_table_from_the_rows(tables):
    _, paths = tables
    rows = tab.load(paths)
    refs = tab.reference_points(rows)
    ref = refs["f"][0]
    sw = next(h for h in tab.hv_table(rows, refs) if h["gait"] == "sidewinding")
    assert sw["n_random"] == 60 and sw["budget"] == 20
    assert sw["hv_random"] == pytest.approx(hypervolume(_front(paths[0]), ref))
    assert sw["hv_random_budget"][0] == pytest.approx(hypervolume(_front(paths[0], 20), ref))
    assert len(sw["hv_random_budget"]) == 3
    assert sorted(sw["methods"]["optuna"]) == pytest.approx(sorted(
        [hypervolume(_front(paths[1]), ref), hypervolume(_front(paths[2]), ref)]))


def test_report_written(tables, tmp_path):
    _, paths = tables
    text = rep.write_report(paths, tmp_path / "o.md", tmp_path / "fig", pictures=False)
    assert "| (f) | SW | 60 |" in text and "| (f) | SL | 40 |" in text
    assert "## Lifting patterns against the paper's criteria" in text
    assert (tmp_path / "fig" / "opt_fronts.png").stat().st_size > 1000
    assert (tmp_path / "fig" / "opt_patterns.png").stat().st_size > 1000
    pt, = tab.pattern_table(tab.load(paths), tab.reference_points(tab.load(paths)))
    assert pt["n"] == 30 and len(pt["gains"]) == 3
    assert all(math.isfinite(g) and g > 0 for _, g in pt["gains"])


def test_command_line(tables, tmp_path, capsys):
    from snake_study.cli import optimize_report as cli
    _, paths = tables
    out = tmp_path / "cli" / "o.md"
    assert cli.main([str(out), str(tmp_path / "figs"), *map(str, paths), "--no-pictures"]) == 0
    assert out.read_text().startswith("# Beyond the paper")
    assert capsys.readouterr().out == f"optimize_report: {out}\n"
    with pytest.raises(SystemExit) as e:
        cli.main([str(out), str(tmp_path / "figs"), str(tmp_path / "missing.csv")])
    assert e.value.code == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "missing.csv' is not a table file" in err


def test_best_pattern_picture(tmp_path):
    row = {"gait": "sinus_lifting", "k_phi": 0.92, "phase": 0.5, "windows": 1, "alpha": 1.0,
           "omega": 5.0, "c_xo": 0.1, "c_yo": 0.5, "T": 2.0, "links": 16,
           "end_links": "serpenoid", "env": "f"}
    png = plots.plot_best_pattern(row, tmp_path / "p.png")
    assert (tmp_path / "p.png").stat().st_size > 1000 and png.endswith("p.png")
