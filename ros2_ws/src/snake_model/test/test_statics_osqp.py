"""The OSQP fallback of the equilibrium on its own: its zero-force guesses against the exact
solver, and its verdict on shapes that cannot stand."""

import numpy as np
import pytest
from snake_model.physics.statics import solve_equilibrium
from snake_model.physics.statics_osqp import CM_REASON, OsqpEquilibrium

pytest.importorskip("osqp")
M, L, G = 0.5, 0.05, 9.81
MG = M * G


def serpenoid(n, amp, psi, T=2.0):
    i = np.arange(1, n)
    return amp * np.sin(psi - 2 * np.pi * T * i / n)


def test_straight_body_on_the_ground_holds_no_link_at_zero():
    n = 8
    guess = next(OsqpEquilibrium(n, L, MG).guesses(np.zeros(n - 1), np.ones(n, bool)))
    assert guess.dtype == bool and guess.shape == (n,) and not guess.any()


def test_lifted_links_are_never_in_the_guess():
    n = 8
    grounded = np.array([1, 1, 0, 1, 1, 0, 1, 1], bool)
    for guess in OsqpEquilibrium(n, L, MG).guesses(np.zeros(n - 1), grounded):
        if isinstance(guess, str):
            break
        assert not np.any(guess & ~grounded)


def test_centre_of_mass_off_the_support_is_reported():
    # a straight body held on its three head links only: the centre of mass (mid-body) lies
    # outside the support segment, so no p >= 0 balances the weight
    n = 8
    grounded = np.zeros(n, bool)
    grounded[:3] = True
    assert not solve_equilibrium(np.zeros(n - 1), grounded, M, L, G).solved
    out = list(OsqpEquilibrium(n, L, MG).guesses(np.zeros(n - 1), grounded))
    assert isinstance(out[0], str) and out[0].startswith(CM_REASON)
    assert len(out) == 1  # nothing more is tried


def band_mask(phi, amp):
    pe = np.concatenate(([0.0], phi, [0.0]))  # phi_0 = phi_n = 0 for the end links
    return (np.abs(pe[:-1]) < 0.92 * amp) & (np.abs(pe[1:]) < 0.92 * amp)


@pytest.mark.parametrize("amp, psi, held", [
    (0.6, 3 * np.pi / 8, 1), (0.6, np.pi / 2, 2), (0.9, 5 * np.pi / 8, 1), (1.2, np.pi / 2, 1),
    (1.2, 0.4, 0),
])
def test_guess_is_the_exact_active_set(amp, psi, held):
    # sinus-lifting band masks: the exact solver holds `held` grounded links at p = 0, and
    # OSQP's guess (p below 1e-6 m g) names the same links
    n = 16
    phi = serpenoid(n, amp, psi)
    grounded = band_mask(phi, amp)
    ref = solve_equilibrium(phi, grounded, M, L, G)
    assert ref.solved
    expected = grounded & (ref.p < 1e-6 * MG)
    assert expected.sum() == held
    guess = next(OsqpEquilibrium(n, L, MG).guesses(phi, grounded))
    assert not isinstance(guess, str)
    np.testing.assert_array_equal(guess, expected)


def test_one_problem_serves_many_shapes_warm():
    # the sparsity pattern is fixed: the same object answers shape after shape, and agrees
    # with a fresh problem at each
    n, amp = 12, 0.9
    warm = OsqpEquilibrium(n, L, MG)
    for psi in np.linspace(0.0, 2 * np.pi, 7):
        phi = serpenoid(n, amp, psi)
        g = np.ones(n, bool)
        a = next(warm.guesses(phi, g))
        b = next(OsqpEquilibrium(n, L, MG).guesses(phi, g))
        np.testing.assert_array_equal(a, b)
