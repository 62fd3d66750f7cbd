"""The O(n) equilibrium kernels (statics_chain.py, statics_kkt.py) against dense references
built here from the matrices of eqs 34-40 (statics.equilibrium_matrices), not from the kernels:
the walk of eq 33, the minimum-norm solve and its multipliers, and the rank test."""

import numpy as np
import pytest
from snake_model.physics.statics import (
    EquilibriumSolver,
    equilibrium_matrices,
    equilibrium_residual,
)
from snake_model.physics.statics_chain import walk
from snake_model.physics.statics_kkt import ChainEquilibrium

M, L, G = 0.5, 0.05, 9.81
MG = M * G


def dense(phi: np.ndarray) -> tuple[np.ndarray, ...]:
    """N, F, K and the two tail rows: n_roll = N tau, f = F tau, p = m g - K tau, from rows
    1..n-1 of eqs 36 and 35 solved for n_roll and f, eq 34 for p, and row n of each (that of
    eq 36 divided by -cos phi_{n-1}: n_{n-1} = 0)."""
    k = phi.size
    D, D_c, D_bar_c, A, S_bar, S_tilde = equilibrium_matrices(phi, L)
    N = np.linalg.solve(D_bar_c[:k], S_bar[:k])  # eq 36
    F = np.linalg.solve(L * A[:k], S_tilde[:k] @ N + D_c[:k])  # eq 35
    tail = np.vstack(((D_bar_c[k] @ N - S_bar[k]) / -np.cos(phi[-1]),
                      S_tilde[k] @ N + D_c[k] - L * A[k] @ F))
    return N, F, D @ F, tail


def reference(phi: np.ndarray, zero: np.ndarray) -> tuple[np.ndarray, np.ndarray, float]:
    """Minimum-norm tau with the tail rows and K_i tau = m g on the zero-force links, the
    multipliers of the unit rows (zero-force rows first, then the tail rows) and the smallest
    singular value of the unit rows, by SVD."""
    _, _, K, tail = dense(phi)
    tail = tail[np.abs(tail).max(axis=1) > 0]
    C = np.vstack((K[zero], tail))
    d = np.concatenate((np.full(zero.sum(), MG), np.zeros(tail.shape[0])))
    norms = np.linalg.norm(C, axis=1)
    C, d = C / norms[:, None], d / norms
    U, sv, Vt = np.linalg.svd(C, full_matrices=False)
    with np.errstate(divide="ignore", invalid="ignore"):  # a rank-deficient C: sv[-1] = 0
        return Vt.T @ ((U.T @ d) / sv), U @ ((U.T @ d) / sv**2), sv[-1] / sv[0]


def random_case(rng, n):
    amp = rng.uniform(0.1, 1.0)
    phi = amp * np.sin(rng.uniform(0, 2 * np.pi) + rng.uniform(0.2, 1.2) * np.arange(n - 1))
    grounded = rng.random(n) < rng.uniform(0.4, 1.0)
    active = grounded & (rng.random(n) < 0.2)
    return phi, grounded, active


def test_walk_is_eq_33_walked_from_the_head():
    rng = np.random.default_rng(3)
    for n in (4, 9, 33, 64):
        phi, tau = rng.uniform(-1.3, 1.3, n - 1), rng.normal(size=n - 1)
        N, F, K, tail = dense(phi)
        n_roll, f, p, ends = np.empty(n - 1), np.empty(n - 1), np.empty(n), np.empty(2)
        walk(np.cos(phi), np.sin(phi), tau, MG, L, n_roll, f, p, ends)
        np.testing.assert_allclose(n_roll, N @ tau, atol=1e-11)
        np.testing.assert_allclose(f, F @ tau, atol=1e-9)
        np.testing.assert_allclose(p, MG - K @ tau, atol=1e-9)
        np.testing.assert_allclose(ends, tail @ tau, atol=1e-11)
        assert p.sum() == pytest.approx(n * MG, abs=1e-9)  # eq 34 summed: D f sums to zero


@pytest.mark.parametrize("n", [4, 5, 8, 16, 31, 64])
def test_chain_solve_matches_the_dense_minimum_norm_solve(n):
    rng = np.random.default_rng(n)
    solver = ChainEquilibrium(n, L, MG, 1e-12, 1e-9)
    compared = 0
    for _ in range(60):
        phi, grounded, active = random_case(rng, n)
        zero = ~grounded | active
        solver.reduce(phi)
        ok = solver.kkt(grounded.view(np.uint8), active.view(np.uint8))
        if zero.sum() + 2 > n - 1:
            assert not ok  # more rows than torques: the SVD decides
            continue
        tau, nu, rcond = reference(phi, zero)
        if rcond < 1e-13:
            assert not ok  # rank-deficient: detected, not solved
            continue
        if rcond < 1e-6:
            continue  # near the threshold either answer is allowed
        assert ok
        a = solver.arrays
        scale = max(1.0, np.abs(tau).max())
        np.testing.assert_allclose(a["tau"], tau, atol=1e-9 * scale)
        np.testing.assert_allclose(a["nu"][:nu.size], nu, atol=1e-8 * max(1.0, np.abs(nu).max()))
        p = np.where(zero, 0.0, a["p"])
        assert p.sum() == pytest.approx(n * MG, abs=1e-8 * scale)
        assert np.all(a["p"][zero] == 0.0)
        compared += 1
    assert compared >= 10


def test_rank_deficient_rows_are_detected():
    # n = 4, T = 2: phi = (-a, a, -a) makes the two tail rows parallel (a rank-1 pair)
    solver = ChainEquilibrium(4, L, MG, 1e-12, 1e-9)
    phi = 0.2 * np.array([-1.0, 1.0, -1.0])
    assert reference(phi, np.zeros(4, bool))[2] < 1e-13
    solver.reduce(phi)
    ones, none = np.ones(4, np.uint8), np.zeros(4, np.uint8)
    assert not solver.kkt(ones, none)
    eq = EquilibriumSolver(4, M, L, G).solve(phi, np.ones(4, bool))
    assert eq.solved and eq.degenerate  # the SVD path answers and flags it
    assert equilibrium_residual(phi, np.ones(4, bool), eq, M, L, G) < 1e-9
    solver.reduce(phi + np.array([0.0, 0.01, 0.0]))  # off the symmetric shape: full rank
    assert solver.kkt(ones, none)


@pytest.mark.parametrize("n", [4, 8, 16, 32, 64])
def test_solver_equilibria_along_a_serpenoid(n):
    """solve() and solve_path() give equilibria: residual of eqs 33-36, sum p = n m g, p >= 0,
    p = 0 on the lifted links; solve_path's rows are solve()'s."""
    solver, path = EquilibriumSolver(n, M, L, G), EquilibriumSolver(n, M, L, G)
    amp = 0.7
    j = np.arange(1, n)
    psis = np.linspace(0.0, 1.0, 12)
    phis = np.array([amp * np.sin(psi - 4 * np.pi * j / n) for psi in psis])
    grounded = np.ones(n, bool)
    grounded[n // 3:n // 3 + max(1, n // 8)] = False
    p, tau, solved = path.solve_path(phis, grounded, np.zeros_like(phis))
    for i, phi in enumerate(phis):
        e = solver.solve(phi, grounded)
        assert e.solved and solved[i], e.reason
        assert e.p.sum() == pytest.approx(n * MG, abs=1e-9)
        assert equilibrium_residual(phi, grounded, e, M, L, G) < 1e-9
        assert np.all(e.p >= 0.0) and np.all(e.p[~grounded] == 0.0)
        np.testing.assert_allclose(p[i], e.p, atol=1e-9)
        np.testing.assert_allclose(tau[i], e.tau_hat, atol=1e-9)
