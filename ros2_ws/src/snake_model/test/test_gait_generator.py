"""Gait shapes and the gait generator, checked against eq 54 written out and finite differences."""

import math

import numpy as np
import pytest
from snake_model.gait.gait_generator import GaitGenerator
from snake_model.gait.gait_shapes import Blend, Serpenoid, smoothstep
from snake_model.gait.rules import serpenoid_mask

N = 16


def eq54(psi: float, alpha: float, T: float, n: int = N) -> np.ndarray:
    """phi_i = alpha beta sin(psi - beta i), beta = 2 pi T / n, joints i = 0..n (written out)."""
    beta = 2 * math.pi * T / n
    return np.array([alpha * beta * math.sin(psi - beta * i) for i in range(n + 1)])


def fd(f, t: float, h: float = 1e-5) -> tuple[np.ndarray, np.ndarray]:
    """Central first and second differences of f at t."""
    return (f(t + h) - f(t - h)) / (2 * h), (f(t + h) - 2 * f(t) + f(t - h)) / h**2


def test_smoothstep_values_and_derivatives() -> None:
    assert smoothstep(-1.0) == (0.0, 0.0, 0.0) and smoothstep(2.0) == (1.0, 0.0, 0.0)
    assert smoothstep(0.5)[0] == 0.5
    for x in (0.1, 0.4, 0.8):
        d1, d2 = fd(lambda u: np.array(smoothstep(u)[0]), x)
        assert smoothstep(x)[1] == pytest.approx(float(d1), rel=1e-6)
        assert smoothstep(x)[2] == pytest.approx(float(d2), rel=1e-4)


def test_serpenoid_shape_is_eq_54() -> None:
    s = Serpenoid(1.0, 2.0, N)
    phi, phi_dot, phi_ddot = s.eval(0.7, 5.0, 0.0)
    assert np.allclose(phi, eq54(0.7, 1.0, 2.0), atol=1e-15)
    d1, d2 = fd(lambda t: eq54(5.0 * t, 1.0, 2.0), 0.14)
    assert np.allclose(phi_dot, d1, atol=1e-7) and np.allclose(phi_ddot, d2, atol=1e-3)
    assert s.amplitude(0.0) == pytest.approx(2 * math.pi * 1.0 * 2.0 / N)


def test_blend_goes_smoothly_from_old_to_new() -> None:
    omega, t0, ramp = 5.0, 0.3, 0.5
    old, new = Serpenoid(1.0, 2.0, N), Serpenoid(0.6, 1.5, N)
    b = Blend(old, new, t0, ramp)

    def phi(t):
        return b.eval(omega * t, omega, t)[0]
    assert np.allclose(phi(t0), eq54(omega * t0, 1.0, 2.0), atol=1e-15)
    assert np.allclose(phi(t0 + ramp), eq54(omega * (t0 + ramp), 0.6, 1.5), atol=1e-15)
    for t in (t0 + 0.1, t0 + 0.25, t0 + 0.45):
        _, phi_dot, phi_ddot = b.eval(omega * t, omega, t)
        d1, d2 = fd(phi, t)
        assert np.allclose(phi_dot, d1, atol=1e-6), t
        assert np.allclose(phi_ddot, d2, atol=1e-3), t
    assert b.settled(t0 + ramp) is new and b.settled(t0) is b
    assert (b.alpha, b.T) == (0.6, 1.5)


def test_steps_end_exactly_on_the_duration() -> None:
    g = GaitGenerator('sidewinding', 1.0, 5.0, 2.0, N, 0.01, duration=0.105)
    steps = []
    while not g.finished():
        steps.append(g.next())
    assert [s.step for s in steps] == list(range(12))
    assert steps[-1].last and steps[-1].dt == 0.0 and steps[-1].t == 0.105
    assert steps[-2].dt == pytest.approx(0.005) and not steps[-2].last
    assert sum(s.dt for s in steps) == pytest.approx(0.105, abs=1e-15)
    for s in steps[:-1]:
        assert s.t == pytest.approx(0.01 * s.step)


def test_a_step_holds_the_midpoint_shape_and_its_mask() -> None:
    g = GaitGenerator('sidewinding', 1.0, 5.0, 2.0, N, 0.01)
    for _ in range(7):
        s = g.next()
    psi_mid = s.psi + 0.5 * 5.0 * s.dt
    assert s.psi == pytest.approx(5.0 * 0.06)
    assert np.allclose(s.phi, eq54(s.psi, 1.0, 2.0)[1:-1], atol=1e-14)
    assert np.allclose(s.phi_hold, eq54(psi_mid, 1.0, 2.0)[1:-1], atol=1e-14)
    want = serpenoid_mask(psi_mid, 1.0, 2.0, N, 'sidewinding', 1.0, 'serpenoid')
    assert np.array_equal(s.grounded, want)


def test_a_run_time_omega_change_keeps_the_phase_continuous() -> None:
    g = GaitGenerator('sidewinding', 1.0, 5.0, 2.0, N, 0.01)
    a = [g.next() for _ in range(10)]
    g.omega = 2.0
    b = [g.next() for _ in range(2)]
    assert b[0].psi == pytest.approx(a[-1].psi + 5.0 * 0.01)
    assert b[1].psi == pytest.approx(b[0].psi + 2.0 * 0.01)
    assert np.max(np.abs(b[0].phi - a[-1].phi)) < 0.05
