"""The serpenoid (eqs 53-55) against independent references."""

import numpy as np
import pytest
from snake_model.gait.serpenoid import phi_max, serpenoid


@pytest.mark.parametrize(("omega", "alpha", "T", "n"), [(5.0, 1.0, 2.0, 16), (0.3, 0.4, 1.0, 9)])
def test_rates_are_the_time_derivatives_of_eq_54(omega, alpha, T, n):
    """phi_dot and phi_ddot against central finite differences of phi(t) = eq 54 at psi = wt."""
    h = 1e-5 / omega
    for t in np.linspace(0.0, 3.0, 7) / omega:
        phi = [serpenoid(omega * s, omega, alpha, T, n)[0] for s in (t - h, t, t + h)]
        _, phi_dot, phi_ddot = serpenoid(omega * t, omega, alpha, T, n)
        np.testing.assert_allclose(phi_dot, (phi[2] - phi[0]) / (2 * h), atol=1e-8 * omega)
        np.testing.assert_allclose(phi_ddot, (phi[2] - 2 * phi[1] + phi[0]) / h**2,
                                   atol=1e-4 * omega**2)


def test_eq_54_by_hand_and_its_peak():
    n, T, alpha = 16, 2.0, 0.9
    beta = 2 * np.pi * T / n  # the phase lag between joints (eq 54)
    phi, _, _ = serpenoid(0.7, 1.0, alpha, T, n)
    np.testing.assert_allclose(phi, alpha * beta * np.sin(0.7 - beta * np.arange(1, n)),
                               rtol=1e-14)
    assert phi_max(alpha, T, n) == pytest.approx(alpha * beta)
