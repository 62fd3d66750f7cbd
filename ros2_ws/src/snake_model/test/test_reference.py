"""Quintic Hermite joint reference: end conditions and accuracy on a sinusoid."""

import numpy as np
import pytest
from snake_model.physics.reference import hermite5, taylor


def sine(t, w=5.0):
    return np.sin(w * t), w * np.cos(w * t), -w * w * np.sin(w * t)


def test_matches_both_ends():
    a, b = sine(0.3), sine(0.31)
    for got, want in zip(hermite5(a, b, 0.01, 0.0), a, strict=True):
        assert got == pytest.approx(want, abs=1e-12)
    for got, want in zip(hermite5(a, b, 0.01, 0.01), b, strict=True):
        assert got == pytest.approx(want, abs=1e-9)


@pytest.mark.parametrize("dt", [0.01, 0.02])
def test_tracks_a_sinusoid_to_high_order(dt):
    t0 = 0.7
    a, b = sine(t0), sine(t0 + dt)
    for s in np.linspace(0, dt, 7):
        phi, phi_dot, phi_ddot = hermite5(a, b, dt, s)
        p, v, acc = sine(t0 + s)
        assert abs(phi - p) < 1e-12 * (dt / 0.01) ** 6 * 100
        assert abs(phi_ddot - acc) < 1e-5 * (dt / 0.01) ** 4 * 100


def test_taylor_extrapolation():
    phi, phi_dot, phi_ddot = taylor((1.0, 2.0, 4.0), 0.5)
    assert (phi, phi_dot, phi_ddot) == (1.0 + 1.0 + 0.5, 4.0, 4.0)
