"""The engine against a table made by an earlier engine (data/engine_reference.csv, whose first
line names the commit: e93a01f, the numpy engine of 7933128 with the equilibrium-jump
breakpoints of docs/model.md, before the compiled kernels): 200 random cases across gaits,
end-link conventions and the eight environments give the same figures to 1e-9 relative.

Sinus-lifting is held to 5e-9 (4 of its 67 cases differ by 1e-9 to 2.7e-9): at the instants
where its mask switches to four grounded links (one in four), the reduced equilibrium has a
condition number of ~1e17, and any two correct solvers differ there (QR here, normal equations
before) by far more than their rounding elsewhere."""

import csv
from pathlib import Path

import numpy as np
import pytest
from snake_model.engine.simulation import Case, simulate
from snake_model.physics.environments import ENVIRONMENTS

TABLE = Path(__file__).parent / "data" / "engine_reference.csv"


def rows() -> list[dict]:
    with TABLE.open() as f:
        assert f.readline().startswith("# engine reference made by commit ")
        return list(csv.DictReader(f))


def test_table_covers_every_gait_convention_and_environment():
    table = rows()
    assert len(table) == 200
    assert {r["gait"] for r in table} == {"lateral_undulation", "sidewinding", "sinus_lifting"}
    assert {r["end_links"] for r in table} == {"serpenoid", "zero", "single"}
    assert {r["env"] for r in table} == set(ENVIRONMENTS)


@pytest.mark.parametrize("chunk", range(8))
def test_engine_reproduces_the_reference_table(chunk):
    for r in rows()[chunk::8]:
        case = Case(r["gait"], float(r["alpha"]), float(r["omega"]), *ENVIRONMENTS[r["env"]],
                    end_links=r["end_links"])
        res = simulate(case)
        assert res.steps == int(r["steps"]), r
        assert res.infeasible_steps == int(r["infeasible_steps"]), r
        for key in ("speed", "efficiency", "E_yaw", "E_pitch"):
            want = float(r[key])
            got = getattr(res, key)
            rtol = 5e-9 if r["gait"] == "sinus_lifting" else 1e-9
            assert np.isclose(got, want, rtol=rtol, atol=0.0), (key, got, want, r)
