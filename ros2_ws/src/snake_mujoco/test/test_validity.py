"""The validity study's bookkeeping: its grids, the organiser search and its table."""

from pathlib import Path

import pytest
from snake_mujoco.drive import LIFT_HEIGHT
from snake_mujoco.validity import FULL, QUICK, Grid, organisers
from snake_mujoco.validity_report import read_rows, write_table


def test_grids() -> None:
    g = Grid(envs=("a", "b"), omegas=(1.0, 2.0), alphas=(1.0,), heights=(0.002, LIFT_HEIGHT),
             height_envs=("b",), laws=("viscous", "coulomb"))
    pts = g.points()
    # viscous: LU 2 envs x 2 omegas, SW/SL (a) 2 and (b) 2 x 2 heights; coulomb: 3 x 2 x 2
    assert len(pts) == 4 + 2 * (2 + 4) + 12
    assert {p["h"] for p in pts if p["law"] == "coulomb"} == {LIFT_HEIGHT}
    assert len(QUICK.points()) == 36 and len(FULL.points()) == 280


def test_organiser_finds_the_separating_quantity() -> None:
    rows = [{"ratio_speed": 1.0, "ratio_efficiency": 1.0, "resolved": True,
             "holds": q < 0.5, "good_3d": q, "bad_3d": (q * 7.3) % 1.0}
            for q in (0.05, 0.1, 0.2, 0.3, 0.45, 0.6, 0.7, 0.8, 0.9, 0.95)]
    org = organisers(rows, ("good", "bad"))
    assert org["good"]["balanced_accuracy"] == 1.0
    assert org["good"]["threshold"] == pytest.approx(0.45)
    assert org["bad"]["balanced_accuracy"] < 1.0


def test_table_round_trip(tmp_path: Path) -> None:
    rows = [{"gait": "sidewinding", "omega": 2.5, "holds": True, "resolved": False}]
    write_table(rows, tmp_path / "t.csv")
    assert read_rows(tmp_path / "t.csv") == rows
