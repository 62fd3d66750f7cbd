"""Tests of the vertical quasi-static equilibrium solver (paper eqs 33-40)."""

import numpy as np
import pytest
from scipy.linalg import null_space
from scipy.optimize import linprog, minimize
from snake_model.physics.statics import (
    Equilibrium,
    EquilibriumSolver,
    equilibrium_matrices,
    equilibrium_residual,
    normal_forces_from_pitch_torques,
    solve_equilibrium,
)

M, L, G = 0.5, 0.05, 9.81
MG = M * G


def serpenoid(n, amp, psi, T=2.0):
    i = np.arange(1, n)
    return amp * np.sin(psi - 2 * np.pi * T * i / n)


def band_mask(phi, amp):
    pe = np.concatenate(([0.0], phi, [0.0]))  # phi_0 = phi_n = 0 for the end links
    return (np.abs(pe[:-1]) < 0.92 * amp) & (np.abs(pe[1:]) < 0.92 * amp)


def full_system(phi, grounded):
    """Eqs 34-36 as M z = b, z = [n_roll, tau_hat, f, r] (r = grounded p)."""
    n, k = phi.size + 1, phi.size
    D, D_c, D_bar_c, A, S_bar, S_tilde = equilibrium_matrices(phi, L)
    Z, S = np.zeros((n, k)), np.eye(n)[:, grounded]
    Zr = np.zeros_like(S)
    Mx = np.block([[Z, Z, D, S], [S_tilde, D_c, -L * A, Zr], [D_bar_c, -S_bar, Z, Zr]])
    b = np.concatenate((np.full(n, MG), np.zeros(2 * n)))
    return Mx, b


def lp_feasible(phi, grounded):
    Mx, b = full_system(phi, grounded)
    k = phi.size
    bounds = [(None, None)] * (3 * k) + [(0, None)] * int(grounded.sum())
    res = linprog(np.zeros(Mx.shape[1]), A_eq=Mx, b_eq=b, bounds=bounds, method="highs")
    return res.status == 0


def check_solution(e, phi, grounded):
    n = phi.size + 1
    assert e.solved, e.reason
    assert abs(e.p.sum() - n * MG) < 1e-9
    assert equilibrium_residual(phi, grounded, e, M, L, G) < 1e-9
    assert np.all(e.p >= 0.0)
    assert np.all(e.p[~grounded] == 0.0)


def test_straight_all_grounded_exact():
    n = 16
    e = solve_equilibrium(np.zeros(n - 1), np.ones(n, bool), M, L, G)
    assert e.solved
    np.testing.assert_allclose(e.p, MG, rtol=0, atol=1e-12)
    for v in (e.tau_hat, e.n_roll, e.f):
        np.testing.assert_allclose(v, 0.0, rtol=0, atol=1e-12)


def test_hand_worked_straight_beam_three_supports():
    # n = 4, phi = 0, links 1, 2, 4 grounded (p_3 = 0). Positions from the head: x_j = 2 l (j-1).
    # Force balance: p1 + p2 + p4 = 4 mg. Moment balance about the tail joint end of link 4
    # (lever arm of link j is (9 - 2 j) l): 7 p1 + 5 p2 + p4 = 16 mg. One redundancy: with
    # t = p1: p2 = 3 mg - 1.5 t, p4 = mg + 0.5 t. Cut moments (front part, lever (2(k-j)+1) l):
    # tau1 = l (mg - t), tau2 = l (3 (mg - t) + (mg - p2)) = l (mg - 1.5 t), tau3 = -0.5 l t.
    # d/dt ||tau||^2 = 0: -2 (mg - t) - 3 (mg - 1.5 t) + 0.5 t = 0  ->  t = 5 mg / 7.
    grounded = np.array([True, True, False, True])
    e = solve_equilibrium(np.zeros(3), grounded, M, L, G)
    assert e.solved
    np.testing.assert_allclose(e.p, MG * np.array([10, 27, 0, 19]) / 14, atol=1e-12)
    np.testing.assert_allclose(e.tau_hat, L * MG * np.array([4, -1, -5]) / 14, atol=1e-12)
    # joint forces f_k = sum_{j<=k} (mg - p_j)
    np.testing.assert_allclose(e.f, MG * np.array([4, -9, 5]) / 14, atol=1e-12)
    np.testing.assert_allclose(e.n_roll, 0.0, atol=1e-12)


@pytest.mark.parametrize("seed", [0, 4, 6])  # seeds whose direct solve has every p >= 0
def test_determinate_curved_three_grounded_matches_square_solve(seed):
    # bent body, n_g = 3: 3n equations, 3n unknowns -> unique, compare with a direct solve
    rng = np.random.default_rng(seed)
    n = 6
    phi = rng.uniform(-0.4, 0.4, n - 1)
    grounded = np.array([True, False, False, True, False, True])
    Mx, b = full_system(phi, grounded)
    z = np.linalg.solve(Mx, b)
    assert np.all(z[3 * (n - 1):] >= 0)  # the match below is checked, not skipped
    e = solve_equilibrium(phi, grounded, M, L, G)
    assert e.solved
    np.testing.assert_allclose(e.tau_hat, z[n - 1:2 * (n - 1)], atol=1e-10)
    np.testing.assert_allclose(e.p[grounded], z[3 * (n - 1):], atol=1e-10)


@pytest.mark.parametrize("seed", [3, 5])  # seeds whose direct solve has some p < 0
def test_determinate_curved_with_a_negative_normal_force_is_infeasible(seed):
    rng = np.random.default_rng(seed)
    n = 6
    phi = rng.uniform(-0.4, 0.4, n - 1)
    grounded = np.array([True, False, False, True, False, True])
    Mx, b = full_system(phi, grounded)
    z = np.linalg.solve(Mx, b)
    assert np.any(z[3 * (n - 1):] < 0)  # the unique solution pulls on the ground
    assert not solve_equilibrium(phi, grounded, M, L, G).solved


def slsqp_reference(phi, grounded):
    """SLSQP on the full equations, parametrised by their null space: z = z0 + Nz y."""
    Mx, b = full_system(phi, grounded)
    k = phi.size
    z0 = np.linalg.lstsq(Mx, b, rcond=None)[0]
    Nz = null_space(Mx)
    T, R = Nz[k:2 * k], Nz[3 * k:]  # tau_hat and r rows
    res = minimize(lambda y: 0.5 * np.sum((z0[k:2 * k] + T @ y) ** 2), np.zeros(Nz.shape[1]),
                   jac=lambda y: T.T @ (z0[k:2 * k] + T @ y), method="SLSQP",
                   constraints=[{"type": "ineq", "fun": lambda y: z0[3 * k:] + R @ y,
                                 "jac": lambda y: R}],
                   options={"ftol": 1e-14, "maxiter": 500})
    assert res.success, res.message
    return z0[k:2 * k] + T @ res.x


@pytest.mark.parametrize("seed", range(6))
def test_serpenoid_shapes(seed):
    rng = np.random.default_rng(seed)
    n = 16
    solver = EquilibriumSolver(n, M, L, G)
    compared = 0
    for _ in range(20):
        amp, psi = rng.uniform(0.05, 0.7), rng.uniform(0, 2 * np.pi)
        phi = serpenoid(n, amp, psi)
        for grounded in (np.ones(n, bool), band_mask(phi, amp)):
            e = solver.solve(phi, grounded)
            if grounded.sum() < 3:
                assert not e.solved
                continue
            assert e.solved == lp_feasible(phi, grounded)
            if not e.solved:
                assert np.all(np.isnan(e.p)) and e.reason
                continue
            check_solution(e, phi, grounded)
            if compared < 2 and not grounded.all():
                np.testing.assert_allclose(e.tau_hat, slsqp_reference(phi, grounded), atol=1e-6)
                compared += 1
    assert compared > 0


def test_optimality_kkt_of_full_qp():
    # hand-built KKT of the full QP on the active set (lifted + zero-force grounded links)
    n, amp = 16, 0.6
    for psi in np.linspace(0, 2 * np.pi, 7):
        phi = serpenoid(n, amp, psi)
        grounded = band_mask(phi, amp)
        e = solve_equilibrium(phi, grounded, M, L, G)
        if not e.solved:
            continue
        act = grounded & (e.p <= 1e-12)
        keep = grounded & ~act
        Mx, b = full_system(phi, keep)  # active bounds: p fixed to 0
        k, nz = n - 1, Mx.shape[1]
        H = np.zeros((nz, nz))
        H[k:2 * k, k:2 * k] = np.eye(k)
        kkt = np.block([[H, Mx.T], [Mx, np.zeros((Mx.shape[0],) * 2)]])
        sol = np.linalg.lstsq(kkt, np.concatenate((np.zeros(nz), b)), rcond=None)[0]
        np.testing.assert_allclose(e.tau_hat, sol[k:2 * k], atol=1e-9)
        lam = sol[nz:]
        # multiplier of p_j >= 0 for active j: gradient of the Lagrangian wrt p_j = -lam . col
        Mfull, _ = full_system(phi, grounded)
        cols = Mfull[:, 3 * k:][:, act[grounded]]
        assert np.all(-(lam @ cols) <= 1e-9)


@pytest.mark.parametrize("n", [4, 5, 8, 33, 64])
def test_link_counts(n):
    solver = EquilibriumSolver(n, M, L, G)
    rng = np.random.default_rng(n)
    solved = 0
    for _ in range(10):
        amp = rng.uniform(0.1, 0.7)
        phi = serpenoid(n, amp, rng.uniform(0, 2 * np.pi), T=max(1.0, n / 8))
        grounded = band_mask(phi, amp)
        if grounded.sum() < 3:
            continue
        e = solver.solve(phi, grounded)
        assert e.solved == lp_feasible(phi, grounded)
        if e.solved:
            check_solution(e, phi, grounded)
            solved += 1
    assert solved > 0


def test_warm_state_does_not_change_answer():
    n, amp = 16, 0.6
    warm = EquilibriumSolver(n, M, L, G)
    for psi in np.linspace(0, 6, 40):
        phi = serpenoid(n, amp, psi)
        grounded = band_mask(phi, amp)
        a = warm.solve(phi, grounded)
        b = EquilibriumSolver(n, M, L, G).solve(phi, grounded)
        assert a.status == b.status
        if a.solved:
            np.testing.assert_allclose(a.tau_hat, b.tau_hat, atol=1e-10)


def test_infeasible_cases():
    n = 8
    two = np.zeros(n, bool)
    two[[0, 7]] = True
    e = solve_equilibrium(np.zeros(n - 1), two, M, L, G)
    assert e.status == "infeasible" and "3" in e.reason and np.all(np.isnan(e.tau_hat))
    front = np.zeros(n, bool)
    front[:3] = True  # CM at the body centre, behind the last support
    e = solve_equilibrium(np.zeros(n - 1), front, M, L, G)
    assert e.status == "infeasible" and not e.solved
    assert "support polygon" in e.reason
    for v in (e.p, e.tau_hat, e.n_roll, e.f):
        assert np.all(np.isnan(v))
    phi = serpenoid(n, 0.5, 0.3)
    e = solve_equilibrium(phi, front, M, L, G)
    assert not e.solved and not lp_feasible(phi, front)


def test_per_link_form_matches_matrix_form():
    rng = np.random.default_rng(7)
    n = 9
    phi = rng.uniform(-1.4, 1.4, n - 1)
    nr, tau, f, p = (rng.normal(size=s) for s in (n - 1, n - 1, n - 1, n))
    D, D_c, D_bar_c, A, S_bar, S_tilde = equilibrium_matrices(phi, L)
    mat = np.concatenate((D @ f - MG + p, S_tilde @ nr + D_c @ tau - L * A @ f,
                          D_bar_c @ nr - S_bar @ tau))  # eqs 34-36
    z = np.zeros(1)
    fp, tp, np_, ph = (np.concatenate((z, v, z)) for v in (f, tau, nr, phi))
    link = np.zeros((3, n))
    for i in range(1, n + 1):  # eq 33, 1-based, with f_0 = f_n = 0 etc.
        link[0, i - 1] = fp[i] - fp[i - 1] + p[i - 1] - MG
        link[1, i - 1] = (np.sin(ph[i - 1]) * np_[i - 1] + np.cos(ph[i]) * tp[i] - tp[i - 1]
                          - L * (fp[i] + fp[i - 1]))
        link[2, i - 1] = np_[i] - np.cos(ph[i - 1]) * np_[i - 1] - np.sin(ph[i]) * tp[i]
    np.testing.assert_allclose(mat, link.ravel(), atol=1e-13)
    grounded = np.ones(n, bool)
    r = equilibrium_residual(phi, grounded, (p, tau, nr, f), M, L, G)
    assert r == pytest.approx(np.abs(mat).max(), abs=1e-13)
    # p_3 != 0 on a lifted link counts too. On random arrays the residual of eqs 34-36 alone
    # may exceed |p_3|, so check it where eqs 34-36 hold: an equilibrium with every link
    # grounded, link 3 then declared lifted, leaves exactly p_3 as the residual.
    phi_eq = 0.4 * np.sin(np.arange(n - 1))
    eq = EquilibriumSolver(n, M, L, G).solve(phi_eq, grounded)
    assert eq.solved and eq.p[2] > 0.1 * MG
    assert equilibrium_residual(phi_eq, grounded, eq, M, L, G) < 1e-12
    lifted = grounded.copy()
    lifted[2] = False
    assert equilibrium_residual(phi_eq, lifted, eq, M, L, G) == pytest.approx(eq.p[2], rel=1e-9)


def test_pitch_torques_that_load_a_lifted_link_are_refused():
    """normal_forces_from_pitch_torques (what the simulator checks received torques with):
    torques of the all-grounded equilibrium under a mask that lifts link 3 put p_3 on a lifted
    link, and the residual says so (it is p_3); under their own mask it is rounding."""
    n = 9
    phi = 0.4 * np.sin(np.arange(n - 1))
    grounded = np.ones(n, bool)
    eq = EquilibriumSolver(n, M, L, G).solve(phi, grounded)
    p, r = normal_forces_from_pitch_torques(phi, grounded, eq.tau_hat, M, L, G)
    assert r < 1e-12 and p == pytest.approx(eq.p, abs=1e-12)
    assert p.sum() == pytest.approx(n * MG)  # the weight, carried by the grounded links
    p_default, _ = normal_forces_from_pitch_torques(phi, grounded, eq.tau_hat, M, L)  # G = 9.81
    assert p_default.sum() == pytest.approx(n * M * 9.81)  # g defaults to 9.81 m/s^2
    lifted = grounded.copy()
    lifted[2] = False
    p, r = normal_forces_from_pitch_torques(phi, lifted, eq.tau_hat, M, L, G)
    assert r == pytest.approx(eq.p[2], rel=1e-9) and eq.p[2] > 0.1 * MG
    assert p[2] == 0.0 and p[3] == pytest.approx(eq.p[3])


def test_normal_forces_from_pitch_torques():
    n, amp = 16, 0.5
    phi = serpenoid(n, amp, 1.1)
    grounded = band_mask(phi, amp)
    e = solve_equilibrium(phi, grounded, M, L, G)
    assert e.solved
    p, res = normal_forces_from_pitch_torques(phi, grounded, e.tau_hat, M, L, G)
    assert res < 1e-9
    np.testing.assert_allclose(p, e.p, atol=1e-9)
    other = serpenoid(n, amp, 2.5)
    e2 = solve_equilibrium(other, band_mask(other, amp), M, L, G)
    assert e2.solved
    _, res2 = normal_forces_from_pitch_torques(phi, grounded, e2.tau_hat, M, L, G)
    assert res2 > 1e-3


def test_bad_inputs():
    solver = EquilibriumSolver(6, M, L, G)
    ok = np.ones(6, bool)
    with pytest.raises(ValueError, match="phi"):
        solver.solve(np.zeros(4), ok)
    with pytest.raises(ValueError, match="phi"):
        solver.solve(np.array([0, 0, np.nan, 0, 0]), ok)
    with pytest.raises(ValueError, match=r"phi.*pi/2"):
        solver.solve(np.array([0, 0, np.pi / 2, 0, 0]), ok)
    with pytest.raises(ValueError, match="phi"):
        solve_equilibrium(np.array([0, 0, -2.0, 0, 0]), ok, M, L, G)
    with pytest.raises(ValueError, match="grounded"):
        solver.solve(np.zeros(5), np.ones(5, bool))
    with pytest.raises(ValueError, match="grounded"):
        solver.solve(np.zeros(5), np.ones(6))
    with pytest.raises(ValueError, match="tau_hat"):
        normal_forces_from_pitch_torques(np.zeros(5), ok, np.zeros(4), M, L, G)


def test_osqp_fallback_agrees():
    # the OSQP path (used only when the exact active-set path cannot certify KKT)
    n, amp = 16, 0.6
    solver = EquilibriumSolver(n, M, L, G)
    for psi in (0.0, 0.25, 1.0, 3.0):
        phi = serpenoid(n, amp, psi)
        grounded = band_mask(phi, amp)
        ref = solve_equilibrium(phi, grounded, M, L, G)
        solver._reduce(phi)
        out = solver._osqp(phi, grounded, np.cos(phi), np.sin(phi))
        assert out.status == ref.status
        if ref.solved:
            np.testing.assert_allclose(out.tau_hat, ref.tau_hat, atol=1e-10)


def test_result_type():
    e = solve_equilibrium(np.zeros(3), np.ones(4, bool), M, L, G)
    assert isinstance(e, Equilibrium) and e.solved and e.reason == ""
