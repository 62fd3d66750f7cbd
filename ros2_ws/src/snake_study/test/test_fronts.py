"""Sweep-table analysis, plots and the claims report on a hand-made table."""

import csv
import json

import numpy as np
import pytest
from snake_study import fronts, report
from snake_study.cli import fronts as cli

ENVS = {"a": (0.01, 0.03), "e": (0.01, 0.05), "g": (0.01, 0.1), "h": (0.1, 1.0)}
GAIT = {"LU": "lateral_undulation", "SW": "sidewinding", "SL": "sinus_lifting"}


def line(gait, env, vc, slope, scale=1.0, n=6, lo=1e-3, hi=1e-1, pitch=0.0):
    """Front points e = scale * (v / vc) ** slope on [lo, hi], plus one dominated point."""
    v = np.geomspace(lo, hi, n)
    e = scale * (v / vc) ** slope
    ratio = pitch * (v / lo) ** -0.5
    rows = [{"gait": GAIT[gait], "env": env, "speed": s, "efficiency": f, "E_total": 1.0,
             "E_pitch": r, "status": "ok"} for s, f, r in zip(v, e, ratio, strict=True)]
    rows.append({**rows[2], "efficiency": rows[2]["efficiency"] / 2})       # dominated
    rows.append({**rows[2], "status": "error", "speed": "", "efficiency": ""})
    return rows


def table(path, rows):
    cols = ["case_id", "gait", "env", "c_xo", "c_yo", "omega", "alpha", "status", "speed",
            "efficiency", "E_total", "E_pitch", "error"]
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, cols)
        w.writeheader()
        for i, r in enumerate(rows):
            x, y = ENVS[r["env"]]
            w.writerow({"case_id": f"{i:016x}", "c_xo": x, "c_yo": y, "omega": 1.0,
                        "alpha": 0.5, **r})
    return path


def hand_rows(vc_a=6.5e-3):
    rows = []
    # (a): LU steeper than SW, crossing at vc_a; SL above LU only at high speed
    rows += line("LU", "a", vc_a, -1.5) + line("SW", "a", vc_a, -0.5, pitch=0.6)
    rows += line("SL", "a", vc_a, -1.0, scale=0.5, pitch=0.3)
    # (e) -> (g): doubling c_yo multiplies SW by 1.2 and SL by 1.6 -> ratio 0.2/0.6 = 1/3
    for env, ksw, ksl in (("e", 1.0, 1.0), ("g", 1.2, 1.6)):
        rows += line("SW", env, 1e-2, -0.8, ksw, pitch=0.5) + line("SL", env, 1e-2, -0.8, ksl)
    # (h): SW wins, LU wins between 1e-2.5 and 1e-1.5, SW again
    v = np.geomspace(1e-3, 1e-1, 5)                       # x = -3, -2.5, -2, -1.5, -1
    lu = [0.5, 1.4, 1.2, 0.1, -0.4]
    rows += [{"gait": GAIT["LU"], "env": "h", "speed": s, "efficiency": 10.0**y, "E_total": 1,
              "E_pitch": 0, "status": "ok"} for s, y in zip(v, lu, strict=True)]
    rows += line("SW", "h", 1.0, -1.0, scale=0.1, lo=1e-3, hi=1e-1, n=3)  # 10**(-1-x)
    return rows


def test_analyse_hand_made(tmp_path):
    rows = fronts.load_table(table(tmp_path / "t.csv", hand_rows()))
    an = fronts.analyse(rows)
    a = an["envs"]["a"]
    assert a["n_rows"] == 3 * 8 and a["n_points"] == {"LU": 7, "SL": 7, "SW": 7}
    assert len(a["fronts"]["LU"]["speed"]) == 6          # dominated and error rows dropped
    c = a["crossings"]["LU-SW"]
    assert c["speeds"] == pytest.approx([6.5e-3]) and [b[2] for b in c["bands"]] == ["LU", "SW"]
    assert [w[2] for w in a["winners"]] == ["LU", "SW"]
    assert a["best_coverage"] == "SW" and a["best_peak"] == "LU"
    h = an["envs"]["h"]["crossings"]["LU-SW"]
    assert len(h["speeds"]) == 2 and [b[2] for b in h["bands"]] == ["SW", "LU", "SW"]
    gain = an["cyo_doubling"]["e->g"]
    assert gain["SW"]["median"] == pytest.approx(1.2) and gain["SL"]["median"] == pytest.approx(1.6)
    assert set(an["cyo_doubling"]) == {"e->g"}
    assert an["pitch_trend"]["SW"]["a"]["spearman_speed"] == pytest.approx(-1.0)


def test_claims_computed_from_table(tmp_path):
    an = fronts.analyse(fronts.load_table(table(tmp_path / "t.csv", hand_rows())))
    claims = {c["id"]: c["verdict"] for c in report.evaluate_claims(an)}
    assert claims["LU-SW-a"] == "holds"
    assert claims["LU-SW-c"] == "no data"            # env c is not in the table
    assert claims["LU-SW-h"] == "holds"
    assert claims["cyo-doubling"] == "holds"
    assert claims["pitch-larger"] == "holds" and claims["pitch-falls"] == "holds"
    # same table with the (a) crossing ten times faster: the verdict flips
    an = fronts.analyse(fronts.load_table(table(tmp_path / "u.csv", hand_rows(6.5e-2))))
    assert {c["id"]: c["verdict"] for c in report.evaluate_claims(an)}["LU-SW-a"] == "differs"


def test_report_and_plots(tmp_path):
    t = table(tmp_path / "t.csv", hand_rows())
    claims = report.write_results_report(str(t), tmp_path / "docs" / "results.md",
                                         tmp_path / "docs" / "fig", fmt="svg")
    md = (tmp_path / "docs" / "results.md").read_text()
    assert "![fig13_fronts](fig/fig13_fronts.svg)" in md
    assert all(f"**{c['verdict']}**" in md for c in claims) and len(claims) == 14
    for name in ("fig12_scatter", "fig13_fronts", "fig14_pitch_ratio", "fig17_fronts_by_gait"):
        assert (tmp_path / "docs" / "fig" / f"{name}.svg").stat().st_size > 1000


def test_cli(tmp_path, capsys):
    t = str(table(tmp_path / "t.csv", hand_rows()))
    assert cli.main([t, "--plots", str(tmp_path / "p")]) == 0
    out = capsys.readouterr().out
    assert "LU-SW: crossings at 0.0065 m/s" in out and "most efficient overall" in out
    assert (tmp_path / "p" / "fig12_scatter.png").exists()
    assert cli.main([t, "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["envs"]["a"]["best_coverage"] == "SW"
    with pytest.raises(SystemExit) as e:
        cli.main([t, "--format", "gif"])
    assert e.value.code == 2 and "--format" in capsys.readouterr().err


def test_spearman_ties_and_constant():
    assert np.isnan(fronts.spearman(np.arange(5.0), np.zeros(5)))
    assert fronts.spearman(np.arange(4.0), np.array([3.0, 1.0, 1.0, 0.0])) == pytest.approx(
        np.corrcoef([0, 1, 2, 3], [3, 1.5, 1.5, 0])[0, 1])


def test_merge_bands_absorbs_interleaving_noise():
    from snake_study.fronts import merge_bands
    assert merge_bands([(0.1, 0.5, "A"), (0.5, 0.502, "B"), (0.502, 0.9, "A")]) == [
        (0.1, 0.9, "A")]
    assert merge_bands([(0.1, 0.5, "A"), (0.5, 0.9, "B")]) == [(0.1, 0.5, "A"), (0.5, 0.9, "B")]
    three = [(0.01, 0.05, "A"), (0.05, 0.2, "B"), (0.2, 0.9, "A")]  # a real middle band stays
    assert merge_bands(three) == three
    assert merge_bands([(0.1, 0.2, "A"), (0.25, 0.3, "A")]) == [(0.1, 0.3, "A")]  # across a gap
