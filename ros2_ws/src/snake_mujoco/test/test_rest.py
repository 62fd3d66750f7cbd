"""The 3D model at rest against the planar equilibrium (EquilibriumSolver, eqs 33-40).

Tolerances. Every link grounded: m g under each link to 1e-5 relative, as the planar
tau_hat = 0 solution. With links lifted the planar equilibrium is statically indeterminate
(n_g - 3 free torques; the planar model picks the minimum-norm tau_hat) and so is the 3D one
(its floor's compliance picks): what both must share is the load of each grounded group of
links (a run of grounded neighbours), the zero load of the lifted links, the total n m g and
the centre of pressure under the CM. Observed: group loads within 0.012 n m g (sidewinding,
psi = 0.3) and 0.023 n m g (sinus-lifting); stated tolerance 0.03 n m g. The centre of pressure
lies under the CM to 0.1 mm.
"""

import numpy as np
import pytest
from snake_model.engine.case import Case
from snake_model.gait.serpenoid import serpenoid
from snake_model.physics.statics import EquilibriumSolver
from snake_mujoco.drive import LIFT_HEIGHT
from snake_mujoco.rest import rest

GROUP_TOL = 0.03  # of n m g


def _groups(mask: np.ndarray) -> list[np.ndarray]:
    """Runs of neighbouring grounded links."""
    idx = np.flatnonzero(mask)
    return np.split(idx, np.flatnonzero(np.diff(idx) > 1) + 1) if idx.size else []


def test_all_grounded_curved_shape_matches_planar() -> None:
    case = Case("lateral_undulation", 1.0, 1.0, 0.1, 0.5)
    r = case.robot
    phi, _, _ = serpenoid(0.7, 1.0, case.alpha, case.T, r.n)
    mask = np.ones(r.n, dtype=bool)
    planar = EquilibriumSolver(r.n, r.m, r.l, r.g).solve(phi, mask)
    got = rest(r, phi, mask)
    assert np.allclose(planar.p, r.m * r.g)
    assert np.allclose(got.p, planar.p, rtol=1e-5)


@pytest.mark.parametrize("gait, psi", [("sidewinding", 0.3), ("sinus_lifting", 0.3),
                                       ("sidewinding", 2.0)])
def test_lifted_pattern_matches_planar_group_loads(gait: str, psi: float) -> None:
    case = Case(gait, 1.0, 1.0, 0.1, 0.5)
    r = case.robot
    phi, _, _ = serpenoid(psi, 1.0, case.alpha, case.T, r.n)
    mask = case.mask(psi / case.omega)
    assert 3 <= mask.sum() < r.n
    planar = EquilibriumSolver(r.n, r.m, r.l, r.g).solve(phi, mask)
    assert planar.solved
    got = rest(r, phi, mask)
    W = r.weight
    assert got.p.sum() == pytest.approx(W, rel=1e-6)
    assert np.all(got.p[~mask] == 0.0)  # lifted links touch nothing
    assert np.all(got.clearance[~mask] > 0.1 * LIFT_HEIGHT * 0.1)
    for g in _groups(mask):
        assert abs(got.p[g].sum() - planar.p[g].sum()) < GROUP_TOL * W, g
    cop = got.forces @ got.points / got.forces.sum()
    assert np.allclose(cop, got.cm, atol=1e-4)
