"""The RK4 loop (integrator.rk4_steps) against the classical Runge-Kutta step written out
here: the stage states y, y + h/2 k1, y + h/2 k2, y + h k3 and the weights h/6 (1, 2, 2, 1),
each stage evaluated by tracking.closed_loop (checked against independent references in
test_dynamics_laws) with the reference and the friction of that stage; the recorded torques,
joint rates and start states. Small: five links, two states, two or three steps."""

import numpy as np
import pytest
from _fresh_kernels import clear_kernel_caches
from snake_model.physics.dynamics import dynamics_of
from snake_model.physics.integrator import rk4_steps
from snake_model.physics.robot import Robot
from snake_model.physics.tracking import Contact, closed_loop

ROBOT = Robot(n=5, m=0.3, l=0.04)
N, K = ROBOT.n, ROBOT.n - 1
NY = 2 * (N + 2)


@pytest.fixture(autouse=True)
def _fresh_kernels():
    """Each test makes its own kernel objects and cached matrices (_fresh_kernels.py)."""
    clear_kernel_caches()
    yield


def _case(seed, stages, rows):
    rng = np.random.default_rng(seed)
    y = np.concatenate((rng.uniform(-0.5, 0.5, (2, N + 2)), rng.uniform(-1, 1, (2, N + 2))),
                       axis=1)
    refs = rng.uniform(-1, 1, (stages, 3, K))
    c = [rng.uniform(0.1, 1.0, (rows, 2, N)) * s for s in (1.0, 3.0, 0.001)]
    return y, refs, c


def _by_hand(y, refs, stage, c, h, k_p, k_d, held):
    """The classical RK4 step by step, each stage's reference and friction rows."""
    y = y.copy()
    taus, rates, starts = [], [], []
    for i in range(stage.shape[0]):
        starts.append(y.copy())
        ks, tau_i, rate_i = [], [], []
        for j, w in enumerate((0.0, 0.5 * h, 0.5 * h, h)):
            ys = y if j == 0 else y + w * ks[-1]
            s = stage[i, j]
            r = 0 if held else s
            contact = Contact(np.ones(N), c[0][r], c[1][r], c[2][r])
            dy, tau = closed_loop(ys, tuple(refs[s]), contact, ROBOT, k_p, k_d)
            ks.append(dy)
            tau_i.append(tau)
            rate_i.append(ys[:, N + 2 + 3:])
        y = y + h / 6.0 * (ks[0] + 2 * ks[1] + 2 * ks[2] + ks[3])
        taus.append(tau_i)
        rates.append(rate_i)
    return y, np.array(taus), np.array(rates), np.array(starts)


def _run(y, refs, stage, c, h, k_p, k_d, record=True):
    steps = stage.shape[0]
    taus = np.full((steps, 4, 2, K), np.nan)
    rates = np.full_like(taus, np.nan)
    states = np.full((steps if record else 0, 2, NY), np.nan)
    out = y.copy()
    rk4_steps(dynamics_of(ROBOT), out, h, steps, refs, stage, k_p, k_d, *c, taus, rates, states)
    return out, taus, rates, states


@pytest.mark.parametrize("held", [False, True])
def test_rk4_steps_are_the_classical_step_per_stage(held):
    """Three steps, each stage with its own reference (stage indices into refs) and, unless
    the contact is held (one row), its own friction rows; gains on."""
    stage = np.array([[0, 1, 2, 3], [3, 4, 5, 6], [6, 1, 0, 2]], dtype=np.intp)
    y, refs, c = _case(5, 7, 1 if held else 7)
    h, k_p, k_d = 0.02, 4.0, 1.5
    out, taus, rates, states = _run(y, refs, stage, c, h, k_p, k_d)
    want, w_taus, w_rates, w_states = _by_hand(y, refs, stage, c, h, k_p, k_d, held)
    np.testing.assert_allclose(out, want, rtol=1e-12, atol=1e-13)
    np.testing.assert_allclose(taus, w_taus, rtol=1e-11, atol=1e-12)
    np.testing.assert_allclose(rates, w_rates, rtol=1e-12, atol=1e-13)
    np.testing.assert_allclose(states, w_states, rtol=0, atol=0)


def test_one_recorded_step_and_an_unrecorded_run():
    """A single step records its start state; with no rows to record into, the same end."""
    stage = np.array([[0, 1, 1, 2]], dtype=np.intp)
    y, refs, c = _case(6, 3, 3)
    out, _, _, states = _run(y, refs, stage, c, 0.05, 1.0, 0.5)
    want, *_ , w_states = _by_hand(y, refs, stage, c, 0.05, 1.0, 0.5, False)
    np.testing.assert_allclose(out, want, rtol=1e-12, atol=1e-13)
    np.testing.assert_array_equal(states, w_states)
    again, _, _, none = _run(y, refs, stage, c, 0.05, 1.0, 0.5, record=False)
    assert none.shape == (0, 2, NY)
    np.testing.assert_array_equal(again, out)
