"""The equilibrium solver's OSQP fallback (statics.EquilibriumSolver._osqp), called directly on
a shape whose centre of mass is off the support (infeasible: the reason OSQP certifies) and on
one that has an equilibrium (the minimum-norm torques of the full equations, by SLSQP)."""

import numpy as np
import pytest
from snake_model.physics.statics import EquilibriumSolver
from snake_model.physics.statics_osqp import CM_REASON
from test_statics import G, L, M, band_mask, serpenoid, slsqp_reference


@pytest.fixture(autouse=True)
def _fresh_solvers():
    """No solver made before the test (solve_equilibrium's cache) is reused."""
    from snake_model.physics import statics
    statics._cached_solver.cache_clear()
    yield


def test_osqp_fallback_reports_a_centre_of_mass_off_the_support():
    n = 8
    front = np.zeros(n, bool)
    front[:3] = True  # the three head links only: the CM (mid-body) is off their support
    s = EquilibriumSolver(n, M, L, G)
    phi = serpenoid(n, 0.4, 0.3)
    s._reduce(phi)
    e = s._osqp(phi, front, np.cos(phi), np.sin(phi))
    assert e.status == "infeasible" and not e.solved
    assert e.reason == CM_REASON + " (OSQP)"
    assert np.isnan(e.p).all() and np.isnan(e.tau_hat).all()


def test_osqp_fallback_finds_the_minimum_norm_equilibrium():
    n = 8
    grounded = np.ones(n, bool)
    s = EquilibriumSolver(n, M, L, G)
    phi = serpenoid(n, 0.4, 0.3)
    s._reduce(phi)
    e = s._osqp(phi, grounded, np.cos(phi), np.sin(phi))
    assert e.solved
    np.testing.assert_allclose(e.tau_hat, slsqp_reference(phi, grounded), atol=1e-6)
    assert (e.p >= 0).all() and e.p.sum() == pytest.approx(n * M * G, rel=1e-9)


def test_osqp_fallback_at_a_degenerate_shape_certifies_with_the_shape_itself():
    """The degenerate shape of test_statics_paths (n = 16, amplitude 0.3, psi = pi/8, links 1,
    5, 9, 13 grounded: the equations lose rank): the fallback's active-set steps need the SVD
    step, which checks the residual of the equations at the shape's cos and sin. Its answer is
    the exact path's (solve), its normal forces carry the weight."""
    n, amp, psi = 16, 0.3, np.pi / 8
    phi = serpenoid(n, amp, psi)
    grounded = band_mask(phi, amp)
    np.testing.assert_array_equal(np.flatnonzero(grounded), [0, 4, 8, 12])
    s = EquilibriumSolver(n, M, L, G)
    s._reduce(phi)
    e = s._osqp(phi, grounded, np.cos(phi), np.sin(phi))
    assert e.solved
    want = EquilibriumSolver(n, M, L, G).solve(phi, grounded)
    np.testing.assert_allclose(e.tau_hat, want.tau_hat, rtol=0, atol=1e-9)
    assert e.p.sum() == pytest.approx(n * M * G, rel=1e-9) and (e.p[~grounded] == 0).all()


def test_the_certificate_rejects_a_held_link_whose_multiplier_has_the_wrong_sign():
    """The same degenerate shape (the SVD KKT step, statics.EquilibriumSolver._kkt): with no
    grounded link held at p = 0 the point is the optimum (every p > 0, they carry the weight);
    holding link 5 (p = 24.4 N there at the optimum) at p = 0 gives a point that meets the
    equations and p >= 0 but has larger torques: its multiplier has the wrong sign, and the
    certificate must say so (ok_d false, link 5 the worst)."""
    n, amp, psi = 16, 0.3, np.pi / 8
    phi = serpenoid(n, amp, psi)
    grounded = band_mask(phi, amp)
    c, sn = np.cos(phi), np.sin(phi)
    s = EquilibriumSolver(n, M, L, G)
    s._reduce(phi)
    opt, ok_r, ok_p, ok_d, _, _ = s._kkt(c, sn, grounded, np.zeros(n, bool))
    assert ok_r and ok_p and ok_d
    assert (opt.p[grounded] > 1.0).all() and opt.p.sum() == pytest.approx(n * M * G, rel=1e-9)
    held = np.zeros(n, bool)
    held[4] = True
    s = EquilibriumSolver(n, M, L, G)
    s._reduce(phi)
    out, ok_r, ok_p, ok_d, _, worst_d = s._kkt(c, sn, grounded, held)
    assert ok_r and ok_p  # a feasible point: the equations hold, p >= 0
    assert out.p[4] == 0 and out.p.sum() == pytest.approx(n * M * G, rel=1e-9)
    assert np.linalg.norm(out.tau_hat) > np.linalg.norm(opt.tau_hat) * (1 + 1e-6)
    assert not ok_d and worst_d == 4


def test_the_certificate_rejects_torques_that_do_not_balance_the_shape_it_is_handed():
    """The SVD KKT step's residual test, at the degenerate shape: the torques of the shape
    phi, checked against the cos and sin of phi + 1e-3 rad (another shape), leave a residual
    of about 2e-3 (about 4e-4 of m g): not an equilibrium of that shape, to be rejected; at
    the shape's own cos and sin the same torques are accepted (residual at rounding level)."""
    n, amp, psi = 16, 0.3, np.pi / 8
    phi = serpenoid(n, amp, psi)
    grounded = band_mask(phi, amp)
    s = EquilibriumSolver(n, M, L, G)
    s._reduce(phi)
    none = np.zeros(n, bool)
    assert s._kkt(np.cos(phi), np.sin(phi), grounded, none)[1]
    q = phi + 1e-3
    assert not s._kkt(np.cos(q), np.sin(q), grounded, none)[1]


@pytest.mark.parametrize("ends", [[0, 7], [0, 4], [3, 4]])
def test_least_distance_reports_equations_without_solution(ends):
    """n = 8, a bent serpenoid, two links grounded and six lifted (p = 0 on them): the six
    lifted rows and the tail's two rows are 8 equations in the 7 torques, and for a bent
    body they have no solution, so _ldp gives that reason (not an active set)."""
    n = 8
    grounded = np.zeros(n, bool)
    grounded[ends] = True
    s = EquilibriumSolver(n, M, L, G)
    s._reduce(serpenoid(n, 0.4, 0.3))
    assert s._ldp(grounded) == ("equations (34)-(36) have no solution for this shape and "
                                "lifted set")
