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
    both = Grid(envs=("a",), omegas=(1.0,), alphas=(0.5, 1.0), heights=(0.002, LIFT_HEIGHT),
                height_envs=("a",), height_laws=("viscous", "coulomb"))
    # per law: LU 2 alphas, SW and SL 2 alphas x 2 heights
    assert len(both.points()) == 2 * (2 + 2 * 4)
    # QUICK: 2 laws x 3 gaits x 2 envs x 2 alphas x 3 omegas, and SW, SL viscous in (f) at
    # the second height: 2 x 2 x 3; FULL: 2 x 3 x 8 x 3 x 5, and SW, SL viscous in every
    # environment at two more heights at alpha 1: 2 x 8 x 5 x 2
    assert len(QUICK.points()) == 72 + 12 and len(FULL.points()) == 720 + 160
    at_one = Grid(envs=("a",), omegas=(1.0,), alphas=(0.5, 1.0), heights=(0.002, LIFT_HEIGHT),
                  height_envs=("a",), height_alphas=(1.0,))
    assert {(p["alpha"], p["h"]) for p in at_one.points() if p["gait"] == "sidewinding"
            and p["law"] == "viscous"} == {(0.5, LIFT_HEIGHT), (1.0, 0.002), (1.0, LIFT_HEIGHT)}


def test_organiser_finds_the_separating_quantity() -> None:
    # the efficiency holds (within 10 %) where q < 0.5, the speed everywhere but at q = 0.2
    rows = [{"ratio_speed": 1.5 if q == 0.2 else 1.05, "ratio_efficiency": 1.0 if q < 0.5
             else 0.8, "resolved": True, "good_3d": q, "bad_3d": (q * 7.3) % 1.0}
            for q in (0.05, 0.1, 0.2, 0.3, 0.45, 0.6, 0.7, 0.8, 0.9, 0.95)]
    org = organisers(rows, ("good", "bad"), figures=("efficiency",))
    assert org["good"]["balanced_accuracy"] == 1.0
    assert org["good"]["threshold"] == pytest.approx(0.45)
    assert org["bad"]["balanced_accuracy"] < 1.0
    both = organisers(rows, ("good",))  # speed and efficiency: q = 0.2 fails
    assert both["good"]["balanced_accuracy"] < 1.0


def test_table_round_trip(tmp_path: Path) -> None:
    rows = [{"gait": "sidewinding", "omega": 2.5, "holds": True, "resolved": False}]
    write_table(rows, tmp_path / "t.csv")
    assert read_rows(tmp_path / "t.csv") == rows
