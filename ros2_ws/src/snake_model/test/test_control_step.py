"""Physics: one control step without ROS, against references that do not use its code."""

import numpy as np
import pytest
from snake_model.engine.control_step import Physics
from snake_model.physics.robot import Robot

N = 8


def physics(h: float = 0.01) -> Physics:
    return Physics(Robot(n=N), 0.1, 0.5, 400.0, 40.0, h)


def test_a_straight_snake_at_rest_stays_at_rest() -> None:
    p = physics()
    zero = np.zeros(N - 1)
    y0 = p.initial_state(0.3, zero, zero)
    assert np.array_equal(y0[:3], [0.0, 0.0, 0.3]) and not np.any(y0[N + 2:])
    ref = (zero, zero, zero)
    contact = p.contact(np.full(N, p.robot.m * p.robot.g))
    y1 = p.integrate(y0, ref, ref, 0.05, contact)
    assert np.allclose(y1, y0, atol=1e-12)


def test_the_centre_of_mass_is_the_mean_of_the_link_centres() -> None:
    p = physics()
    phi = np.linspace(-0.3, 0.4, N - 1)
    y = p.initial_state(0.2, phi, np.zeros(N - 1))
    theta = 0.2 + np.concatenate(([0.0], np.cumsum(phi)))  # link i: theta_1 + phi_1..phi_i-1
    u = np.column_stack((np.cos(theta), np.sin(theta)))
    l = p.robot.l
    centres = 2 * l * np.cumsum(u, axis=0) - l * u  # head joint at the origin, links of 2l
    assert np.allclose(p.cm(y), centres.mean(axis=0), atol=1e-12)


def test_cm_velocity_is_the_derivative_of_cm_along_a_step() -> None:
    p = physics()
    phi = np.linspace(-0.3, 0.4, N - 1)
    rates = np.linspace(0.5, -0.2, N - 1)
    y = p.initial_state(0.2, phi, rates)
    ref = (phi, rates, np.zeros(N - 1))
    contact = p.contact(np.full(N, p.robot.m * p.robot.g))
    h = 1e-4
    y_next = p.integrate(y, ref, None, h, contact)
    fd = (p.cm(y_next) - p.cm(y)) / h
    assert np.allclose(p.cm_velocity(y), fd, atol=2e-3 * max(1.0, np.abs(fd).max()))


def test_on_substep_sees_every_substep_but_the_last() -> None:
    p = physics(h=0.002)
    zero = np.zeros(N - 1)
    y0 = p.initial_state(0.0, zero, zero)
    seen = []
    end = (zero + 0.01, zero, zero)
    p.integrate(y0, (zero, zero, zero), end, 0.01, p.contact(np.full(N, 1.0)), seen.append)
    assert seen == pytest.approx([0.002, 0.004, 0.006, 0.008])
