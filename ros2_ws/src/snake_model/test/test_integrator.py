"""The one RK4 loop (integrator.rk4_steps) and its quadrature (rk4_weights), by hand-worked
cases: exact on polynomials RK4 integrates exactly, fourth order on the full dynamics."""

import numpy as np
import pytest
from snake_model.physics.dynamics import dynamics_of
from snake_model.physics.integrator import rk4_steps, rk4_weights
from snake_model.physics.robot import Robot

ROBOT = Robot(n=6)
K = ROBOT.n - 1


def _run(y0: np.ndarray, u: np.ndarray, h: float, steps: int, c_y: float = 0.0) -> np.ndarray:
    """rk4_steps with one constant reference (phi_ddot = u) and friction held."""
    refs = np.zeros((1, 3, K))
    refs[0, 2] = u
    index = np.zeros((steps, 4), dtype=np.intp)
    c = np.full((1, 1, ROBOT.n), c_y)
    taus = np.empty((steps, 4, 1, K))
    y = y0.reshape(1, -1).copy()
    rk4_steps(dynamics_of(ROBOT), y, h, steps, refs, index, 0.0, 0.0, 0.2 * c, c, 1e-4 * c,
              taus, np.empty_like(taus), np.empty((0, 1, y.shape[1])))
    return y[0]


def _start() -> np.ndarray:
    rng = np.random.default_rng(3)
    q = np.concatenate(([0.1, -0.2, 0.3], rng.uniform(-0.5, 0.5, K)))
    return np.concatenate((q, rng.normal(size=ROBOT.n + 2)))


def test_rk4_weights_integrate_cubics_exactly():
    h, steps = 0.1, 7
    t0 = np.arange(steps)[:, None] * h
    stage_t = t0 + np.array([0.0, 0.5, 0.5, 1.0]) * h  # RK4's stage times
    values = 2.0 * stage_t**3 - stage_t + 1.0
    T = steps * h
    assert np.isclose(rk4_weights(values, h), 0.5 * T**4 - 0.5 * T**2 + T, rtol=1e-14)


def test_joints_follow_a_constant_acceleration_exactly():
    """phi_ddot = u: phi(t) = phi0 + phi_dot0 t + u t^2 / 2, a polynomial RK4 integrates
    exactly, whatever the base does."""
    y0, u = _start(), np.linspace(-1.0, 1.0, K)
    n2, h, steps = ROBOT.n + 2, 0.01, 50
    y = _run(y0, u, h, steps, c_y=0.7)
    t = h * steps
    assert np.allclose(y[3:n2], y0[3:n2] + y0[n2 + 3:] * t + 0.5 * u * t * t, atol=1e-12)
    assert np.allclose(y[n2 + 3:], y0[n2 + 3:] + u * t, atol=1e-12)


def test_fourth_order_on_the_full_dynamics():
    y0, u = _start(), np.linspace(-2.0, 2.0, K)
    T = 0.4
    ref = _run(y0, u, T / 512, 512, c_y=2.0)
    errors = [np.abs(_run(y0, u, T / s, s, c_y=2.0) - ref).max() for s in (16, 32)]
    assert errors[1] > 0 and 12.0 < errors[0] / errors[1] < 20.0  # 2^4 = 16


def test_rk4_weights_by_hand():
    """The RK4 quadrature h/6 (1, 2, 2, 1) of each step, summed over the steps, per joint."""
    values = np.zeros((2, 4, 2))
    values[0, :, 0] = (0.0, 1.0, 3.0, 0.0)  # stages 1 and 2 differ: 2 * 1 + 2 * 3 = 8
    values[1, :, 1] = (6.0, 0.0, 0.0, 6.0)  # the ends only: 6 + 6 = 12
    got = rk4_weights(values, 0.3)
    assert got.shape == (2,)
    assert got == pytest.approx([0.3 / 6 * 8, 0.3 / 6 * 12], rel=1e-15)
