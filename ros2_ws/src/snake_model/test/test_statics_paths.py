"""The rare paths of the equilibrium solver (statics.py: the SVD minimum-norm solve, the
least-distance active set, the SVD KKT step, the infeasible result), each called directly on
small cases and checked against references built here: numpy's pseudo-inverse, the dense
reduced matrices of eqs 34-40 (test_statics_chain.dense), and the minimum-norm QP of the full
equations by SLSQP (test_statics.slsqp_reference)."""

import numpy as np
import pytest
from snake_model.physics.statics import EquilibriumSolver, _shifted
from snake_model.physics.statics_osqp import CM_REASON
from test_statics import MG, G, L, M, band_mask, full_system, serpenoid, slsqp_reference


@pytest.fixture(autouse=True)
def _fresh_solvers():
    """No solver made before the test (solve_equilibrium's cache) is reused."""
    from snake_model.physics import statics
    statics._cached_solver.cache_clear()
    yield


def _solver(n):
    return EquilibriumSolver(n, M, L, G)


# --------------------------------------------------------------------------- _min_norm

@pytest.mark.parametrize("scale", [1.0, 0.05])
def test_min_norm_is_the_pseudo_inverse_solution(scale):
    """tau = pinv(C) d (the minimum-norm least-squares solution) and nu = pinv(C C^T) d
    (tau = C^T nu), for a rank-deficient wide C (rank 2 of 3 rows), a rank-one C and a tall
    full-rank one; the degenerate flag is set for C with no more rows than columns."""
    rng = np.random.default_rng(1)
    s = _solver(6)
    a, b = rng.normal(size=(2, 5))
    cases = [np.vstack((a, b, a + 2 * b)), np.vstack((a, 3 * a)), rng.normal(size=(6, 5)),
             np.array([[1.0, 0, 0, 0, 0], [2.0, 0, 0, 0, 0]])]
    for C in cases:
        C = scale * C
        d = rng.normal(size=C.shape[0])
        tau, nu = s._min_norm(C, d)
        np.testing.assert_allclose(tau, np.linalg.pinv(C, rcond=1e-11) @ d, rtol=1e-8,
                                   atol=1e-9 * np.abs(tau).max())
        if C.shape[0] <= C.shape[1]:
            np.testing.assert_allclose(C.T @ nu, tau, rtol=1e-8, atol=1e-12)
            np.testing.assert_allclose(nu, np.linalg.pinv(C @ C.T, rcond=1e-11) @ d,
                                       rtol=1e-7, atol=1e-9 * np.abs(nu).max())
        assert s._rank_deficient == (C.shape[0] <= C.shape[1])
    square = scale * np.vstack((a, b, a - b, 2 * a, b + a))  # 5 x 5, rank 2
    s._min_norm(square, np.ones(5))
    assert s._rank_deficient


# -------------------------------------------------------------------------------- _ldp

def _strictly_active(phi, grounded):
    """The grounded links the minimum-norm QP holds at p = 0 (SLSQP on the full equations):
    the null-space parametrisation gives p from tau_hat."""
    tau = slsqp_reference(phi, grounded)
    Mx, b = full_system(phi, grounded)
    k = phi.size
    z0 = np.linalg.lstsq(Mx, b, rcond=None)[0]
    from scipy.linalg import null_space
    Nz = null_space(Mx)
    y = np.linalg.lstsq(Nz[k:2 * k], tau - z0[k:2 * k], rcond=None)[0]
    r = z0[3 * k:] + Nz[3 * k:] @ y
    p = np.zeros(grounded.size)
    p[grounded] = r
    return grounded & (p < 1e-6 * MG), p


@pytest.mark.parametrize("psi", [0.79, 1.57, 2.36])
def test_least_distance_gives_the_active_set_of_the_optimum(psi):
    """n = 16, amplitude 0.3, the band mask: the optimum holds some grounded links at p = 0,
    and _ldp's guess is exactly those."""
    n, amp = 16, 0.3
    phi = serpenoid(n, amp, psi)
    grounded = band_mask(phi, amp)
    act, p = _strictly_active(phi, grounded)
    assert act.any() and np.all(p[grounded & ~act] > 1e-3 * MG)  # nondegenerate optimum
    s = _solver(n)
    s._reduce(phi)
    guess = s._ldp(grounded)
    assert guess.dtype == bool
    np.testing.assert_array_equal(guess, act)
    # and the active-set steps from it end at once at the optimum
    c, sn = np.cos(phi), np.sin(phi)
    out = s._refine(c, sn, grounded, guess)
    np.testing.assert_allclose(out.tau_hat, slsqp_reference(phi, grounded), atol=1e-6)


def test_least_distance_certifies_a_centre_of_mass_off_the_support():
    n = 8
    front = np.zeros(n, bool)
    front[:3] = True
    s = _solver(n)
    for phi in (np.zeros(n - 1), serpenoid(n, 0.4, 0.3)):
        s._reduce(phi)
        assert s._ldp(front) == CM_REASON


def test_least_distance_with_lifted_links_keeps_their_rows():
    """Links lifted in the middle: the guess from _ldp must make the equality rows of the
    lifted links hold (p = 0 there) at the optimum it leads to."""
    n, amp = 16, 0.3
    phi = serpenoid(n, amp, 1.57)
    grounded = band_mask(phi, amp)
    assert not grounded.all()
    s = _solver(n)
    s._reduce(phi)
    guess = s._ldp(grounded)
    assert not np.any(guess & ~grounded)  # only grounded links are held
    out, ok_r, ok_p, ok_d, _, _ = s._kkt(np.cos(phi), np.sin(phi), grounded, guess)
    assert ok_r and ok_p and ok_d
    np.testing.assert_allclose(out.p[~grounded], 0.0, atol=0)


# ------------------------------------------------------------------- _kkt, the SVD step

def test_svd_kkt_step_matches_the_dense_reference():
    """n = 4, bent, three links grounded and one of them held at zero: more zero forces than
    the chain QR takes (n_e + tail rows > n - 1), so the SVD solves it. The result is the
    minimum-norm tau of the dense rows (test_statics_chain.reference), with p, n_roll, f from
    the dense matrices, and the KKT flags and worst links as worked out from them."""
    from test_statics_chain import dense, reference
    n = 4
    phi = np.array([0.3, -0.2, 0.25])
    grounded = np.array([True, True, False, True])
    active = np.array([False, True, False, False])
    s = _solver(n)
    s._reduce(phi)
    zero = ~grounded | active
    out, ok_r, ok_p, ok_d, wp, wd = s._kkt(np.cos(phi), np.sin(phi), grounded, active)
    N, F, K, _ = dense(phi)
    tau, nu, _ = reference(phi, zero)
    np.testing.assert_allclose(out.tau_hat, tau, atol=1e-10)
    p = MG - K @ tau
    np.testing.assert_allclose(out.n_roll, N @ tau, atol=1e-10)
    np.testing.assert_allclose(out.f, F @ tau, atol=1e-10)
    want_p = np.where(zero, 0.0, np.maximum(p, 0.0))
    np.testing.assert_allclose(out.p, want_p, atol=1e-10)
    assert out.solved and out.degenerate == s._rank_deficient


def test_svd_kkt_flags_on_a_straight_body():
    """phi = 0: the roll row vanishes and is dropped. Straight n = 5 on links 1, 3, 5 with
    link 3 held at zero: the two end links carry the weight, 5 m g / 2 each (by symmetry);
    the flags follow from the dense reference (multipliers zero-force rows first)."""
    from test_statics_chain import dense, reference
    n = 5
    phi = np.zeros(n - 1)
    grounded = np.array([True, False, True, False, True])
    active = np.array([False, False, True, False, False])
    s = _solver(n)
    s._reduce(phi)
    out, ok_r, ok_p, ok_d, wp, wd = s._kkt(np.zeros(n - 1), np.zeros(n - 1), grounded,
                                          active)
    _, _, K, _ = dense(phi)
    zero = ~grounded | active
    tau, nu, _ = reference(phi, zero)
    np.testing.assert_allclose(out.tau_hat, tau, atol=1e-10)
    np.testing.assert_allclose(out.p, [2.5 * MG, 0, 0, 0, 2.5 * MG], atol=1e-10)
    np.testing.assert_allclose(MG - K @ tau, out.p, atol=1e-10)
    assert ok_r and ok_p and wp in (0, 4)
    held = list(np.flatnonzero(zero)).index(2)  # link 3's row among the zero-force rows
    assert ok_d == (nu[held] <= 1e-9 * max(1.0, np.abs(nu).max()))
    assert wd == 2  # the only held grounded link


# ------------------------------------------------------------------- infeasible, shifted

def test_infeasible_result_is_nan_filled_with_its_reason():
    s = _solver(6)
    e = s._infeasible("why")
    assert e.status == "infeasible" and not e.solved and e.reason == "why"
    assert e.p.shape == (6,) and e.tau_hat.shape == e.n_roll.shape == e.f.shape == (5,)
    for v in (e.p, e.tau_hat, e.n_roll, e.f):
        assert np.all(np.isnan(v))
    assert e.n_roll is not e.f and e.n_roll is not e.tau_hat


def test_shifted_moves_the_active_set_with_the_mask():
    """The mask moved one link towards the tail (or the head): the active set moves with
    it; a mask that did not move keeps it; always within the new mask."""
    old = np.array([1, 1, 0, 0, 1, 1, 1, 0], bool)
    act = np.array([1, 0, 0, 0, 0, 1, 0, 0], bool)
    tail = np.concatenate(([False], old[:-1]))  # one link towards the tail
    np.testing.assert_array_equal(_shifted(act, old, tail), np.concatenate(([False], act[:-1]))
                                  & tail)
    head = np.concatenate((old[1:], [False]))
    np.testing.assert_array_equal(_shifted(act, old, head), np.concatenate((act[1:], [False]))
                                  & head)
    same = old.copy()
    same[3] = True  # one link changed, no shift fits better
    np.testing.assert_array_equal(_shifted(act, old, same), act & same)
    cut = old.copy()
    cut[0] = False  # the new mask drops an active link
    np.testing.assert_array_equal(_shifted(act, old, cut), act & cut)


# ------------------------------------------------------------------------ active_step

def test_active_step_follows_its_rule():
    """One primal step (statics_kkt.active_step), case by case as its docstring states: a
    held link whose multiplier has the wrong sign (ok_d false) is freed; else the most
    negative normal force (ok_p false) is held; else, the residual failing, the worst held
    link is freed; else no step."""
    from snake_model.physics.statics_kkt import active_step

    def step(active, ok_r, ok_p, ok_d, wp, wd):
        a = np.array(active, dtype=np.uint8)
        return bool(active_step(a, ok_r, ok_p, ok_d, wp, wd)), a.tolist()

    assert step([1, 1, 0], True, True, False, 2, 0) == (True, [0, 1, 0])  # free link 0
    assert step([1, 1, 0], True, False, False, 2, 1) == (True, [1, 0, 0])  # ok_d first
    assert step([0, 1, 0], True, True, False, 0, -1) == (False, [0, 1, 0])  # none held
    assert step([0, 1, 0], True, False, False, 0, -1) == (True, [1, 1, 0])  # then ok_p
    assert step([0, 0, 0], True, False, True, 2, -1) == (True, [0, 0, 1])  # hold link 2
    assert step([0, 1, 1], True, False, True, 0, 2) == (True, [1, 1, 1])
    assert step([1, 0, 1], False, True, True, 1, 0) == (True, [0, 0, 1])  # residual: free 0
    assert step([0, 1, 1], False, True, True, 0, 2) == (True, [0, 1, 0])
    assert step([0, 1, 1], False, True, True, 0, -1) == (False, [0, 1, 1])
    assert step([0, 1, 1], True, True, True, 0, 1) == (False, [0, 1, 1])  # KKT holds


# ------------------------------------------------------------------- solve_path (solver)

def test_solve_path_rows_are_the_minimum_norm_equilibria():
    """Shapes along a serpenoid under one band mask, then under a mask moved one link: each
    row's tau_hat is the minimum-norm QP's (SLSQP on the full equations), p sums to the
    weight, is zero on lifted links and never negative; solved is a bool array."""
    n, amp = 16, 0.3
    s = _solver(n)
    psis = np.array([0.70, 0.79, 0.88])
    phis = np.array([serpenoid(n, amp, p) for p in psis])
    grounded = band_mask(phis[1], amp)
    rates = np.array([serpenoid(n, amp, p + np.pi / 2) for p in psis])  # d/dpsi, any scale
    for mask in (grounded, np.roll(grounded, 1)):
        if mask.sum() < 3:
            continue
        p, tau, solved = s.solve_path(phis, mask, rates)
        assert solved.dtype == bool and p.shape == (3, n) and tau.shape == (3, n - 1)
        for i in range(3):
            Mx, b = full_system(phis[i], mask)
            from scipy.optimize import linprog
            k = n - 1
            bounds = [(None, None)] * (3 * k) + [(0, None)] * int(mask.sum())
            feasible = linprog(np.zeros(Mx.shape[1]), A_eq=Mx, b_eq=b, bounds=bounds,
                               method="highs").status == 0
            assert solved[i] == feasible
            if not feasible:
                assert np.all(np.isnan(p[i])) and np.all(np.isnan(tau[i]))
                continue
            np.testing.assert_allclose(tau[i], slsqp_reference(phis[i], mask), atol=1e-6)
            assert p[i].sum() == pytest.approx(n * MG, rel=1e-12)
            assert np.all(p[i] >= 0.0) and np.all(p[i][~mask] == 0.0)
    empty = s.solve_path(np.zeros((0, n - 1)), grounded, np.zeros((0, n - 1)))
    assert [a.shape for a in empty] == [(0, n), (0, n - 1), (0,)]
    with pytest.raises(ValueError, match="phi"):
        s.solve_path(np.zeros((2, n - 2)), grounded, np.zeros((2, n - 2)))
    with pytest.raises(ValueError, match="grounded"):
        s.solve_path(phis, grounded[:-1], rates)
    bad = phis.copy()
    bad[2, 3] = 2.0  # a later row out of range
    with pytest.raises(ValueError, match="pi/2"):
        s.solve_path(bad, grounded, rates)


# ------------------------------------------------------------- degenerate shapes (solve)

def test_a_degenerate_shape_is_solved_a_moment_later_along_the_motion():
    """n = 16, amplitude 0.3, psi = pi/8: the band mask grounds links 1, 5, 9, 13 and the
    equations lose rank (degenerate). Given the joint rates, solve() returns the equilibrium
    of the shape a phase step DEGENERATE_STEP * max|phi| / max|phi_dot| further along the
    motion: not degenerate, on the branch the torques follow on both sides (the solves a
    little before and a little after agree with it), not the jump of the instant itself."""
    from snake_model.physics.statics import DEGENERATE_STEP
    n, amp, psi = 16, 0.3, np.pi / 8
    phi = serpenoid(n, amp, psi)
    grounded = band_mask(phi, amp)
    np.testing.assert_array_equal(np.flatnonzero(grounded), [0, 4, 8, 12])
    phi_dot = 0.4 * serpenoid(n, amp, psi + np.pi / 2) / amp  # the motion, max rate < 1
    rate = np.abs(phi_dot).max()
    assert 0.1 < rate < 1.0
    now = _solver(n).solve(phi, grounded)
    assert now.solved and now.degenerate
    assert _solver(n).solve(phi, grounded, np.zeros(n - 1)).degenerate  # no motion: as is
    got = _solver(n).solve(phi, grounded, phi_dot)
    assert got.solved and not got.degenerate
    dt = DEGENERATE_STEP * np.abs(phi).max() / rate
    want = _solver(n).solve(phi + dt * phi_dot, grounded)
    np.testing.assert_allclose(got.tau_hat, want.tau_hat, rtol=0, atol=1e-13)
    for side in (-1.0, 1.0):  # the branch on both sides, ten steps away
        near = _solver(n).solve(phi + side * 10 * dt * phi_dot, grounded)
        assert not near.degenerate
        np.testing.assert_allclose(got.tau_hat, near.tau_hat, atol=1e-5 * L * MG)
    assert np.abs(now.tau_hat - got.tau_hat).max() > 1e-2 * L * MG  # the instant jumps


def test_solve_path_one_row_too_few_links_and_a_degenerate_row():
    """One row; a mask of two grounded links (no row can stand: NaN rows, solved False); and
    the degenerate shape of the test above as a row of a path: solved along the motion, as
    solve() with the row's rates does."""
    n, amp, psi = 16, 0.3, np.pi / 8
    phi = serpenoid(n, amp, psi)
    grounded = band_mask(phi, amp)
    phi_dot = 0.4 * serpenoid(n, amp, psi + np.pi / 2) / amp
    p, tau, solved = _solver(n).solve_path(phi[None], grounded, phi_dot[None])
    want = _solver(n).solve(phi, grounded, phi_dot)
    assert solved.tolist() == [True] and not want.degenerate
    np.testing.assert_allclose(tau[0], want.tau_hat, rtol=0, atol=1e-12)
    np.testing.assert_allclose(p[0], want.p, rtol=0, atol=1e-12)
    two = np.zeros(n, bool)
    two[[0, n - 1]] = True
    p2, tau2, solved2 = _solver(n).solve_path(np.stack((phi, phi)), two, np.stack((phi_dot,) * 2))
    assert solved2.tolist() == [False, False]
    assert np.all(np.isnan(p2)) and np.all(np.isnan(tau2))


def test_solve_equilibrium_takes_g_9_81_by_default():
    from snake_model.physics.statics import solve_equilibrium
    n = 6
    e = solve_equilibrium(np.zeros(n - 1), np.ones(n, bool), M, L)
    np.testing.assert_allclose(e.p, M * 9.81, rtol=1e-14)


def test_input_checks_name_the_shapes():
    from snake_model.physics.statics import solve_equilibrium
    s = _solver(6)
    ok = np.ones(6, bool)
    with pytest.raises(ValueError, match=r"^phi must have shape \(5,\), got \(4,\)$"):
        s.solve(np.zeros(4), ok)
    any_n = r"^phi must have shape \(n-1,\) with n >= 4, got "
    with pytest.raises(ValueError, match=any_n + r"\(2,\)$"):
        solve_equilibrium(np.zeros(2), np.ones(3, bool), M, L, G)
    with pytest.raises(ValueError, match=any_n + r"\(2, 3\)$"):
        solve_equilibrium(np.zeros((2, 3)), np.ones(7, bool), M, L, G)
    with pytest.raises(ValueError, match=r"^grounded must be a bool array of shape \(6,\), got "
                                         r"float64 \(6,\)$"):
        s.solve(np.zeros(5), np.ones(6))
    with pytest.raises(ValueError, match=r"^phi must be finite with every \|phi_i\| < pi/2"):
        s.solve(np.array([0, 0, np.inf, 0, 0]), ok)


def test_solver_parameters_are_checked_and_g_defaults_to_9_81():
    for n in (3, 4.5):
        with pytest.raises(ValueError, match=rf"^n must be an integer >= 4, got {n}$"):
            EquilibriumSolver(n, M, L, G)
    for m, l, g in ((0.0, L, G), (M, 0.0, G), (M, L, 0.0), (M, L, 0.5)):
        if g == 0.5:
            assert EquilibriumSolver(4, m, l, g).g == 0.5  # any positive g
            continue
        with pytest.raises(ValueError, match=r"^m, l, g must be positive, got m="):
            EquilibriumSolver(4, m, l, g)
    e = EquilibriumSolver(6, M, L).solve(np.zeros(5), np.ones(6, bool))
    np.testing.assert_allclose(e.p, M * 9.81, rtol=1e-14)
    assert EquilibriumSolver(6.0, M, L, G).n == 6


def test_a_wrong_warm_active_set_is_left():
    """A solver whose last active set holds one grounded link at zero that the optimum
    loads (the only zero-force row: its multiplier has the wrong sign): the answer is the
    minimum-norm equilibrium of a fresh solver, not the held one."""
    n = 6
    phi = 0.3 * np.sin(np.arange(n - 1) + 0.4)
    grounded = np.ones(n, bool)
    fresh = _solver(n).solve(phi, grounded)
    assert fresh.solved and fresh.p.min() > 0.1 * MG  # every link loaded at the optimum
    for held in range(n):
        warm = _solver(n)
        warm._active = np.zeros(n, bool)
        warm._active[held] = True
        got = warm.solve(phi, grounded)
        np.testing.assert_allclose(got.tau_hat, fresh.tau_hat, atol=1e-12)
        np.testing.assert_allclose(got.p, fresh.p, atol=1e-12)
