"""The graph's 3D engine (control_step.MujocoPhysics) on the simulator's stepping API."""

from __future__ import annotations

import numpy as np
import pytest
from snake_model.gait.serpenoid import serpenoid
from snake_model.physics.robot import Robot
from snake_mujoco.control_step import MujocoPhysics
from snake_mujoco.drive import Lift, MaskLift


def test_mask_lift_is_causal() -> None:
    lift = MaskLift(0.0625, Lift(h=0.005, transition=0.1), 6)
    grounded = np.array([True, True, False, False, True, True])
    lift.hold(grounded)
    z, _ = lift.heights(np.array([0.0]))
    assert z[0, 3] == 0.005 and z[0, 0] == 0.0  # the end point between links 3 and 4
    lift.switch(0.2, np.ones(6, dtype=bool))  # grounded from 0.2: the descent starts there
    z, z_dot = lift.heights(np.array([0.2, 0.25, 0.3]))
    assert z[0, 3] == 0.005 and 0 < z[1, 3] < 0.005 and abs(z[2, 3]) < 1e-15 and z_dot[1, 3] < 0


def test_steps_carry_the_weight_and_publish_the_efforts() -> None:
    r = Robot(n=16)
    physics = MujocoPhysics(r, 0.1, 0.5)
    ref = [np.array(serpenoid(0.05 * k, 5.0, 0.5, 2.0, r.n)) for k in range(4)]
    y = physics.initial_state(0.5, ref[0][0], ref[0][1])
    assert y.shape == (2 * r.n + 8,)
    grounded = np.ones(r.n, dtype=bool)
    for k in range(3):
        contact = physics.contact(np.full(r.n, r.m * r.g), grounded)
        tau, tau_pitch = physics.efforts(y, ref[k], contact, None)
        assert tau.shape == tau_pitch.shape == (r.n - 1,)
        y = physics.integrate(y, ref[k], ref[k + 1], 0.01, contact)
    weight = r.n * r.m * r.g
    assert abs(physics.contact(np.zeros(r.n)).p.sum() / weight - 1) < 0.05
    assert np.all(np.isfinite(y)) and np.allclose(physics.cm(y), y[-4:-2])


def _step_masks(steps: int, dt: float, n: int, omega: float) -> np.ndarray:
    """Sinus-lifting's masks of consecutive control steps (alpha 1, T 2), read as the gait
    node reads them: the rule at the phase of each step's midpoint."""
    from snake_model.gait.rules import grounding_rule
    rule = grounding_rule("sinus_lifting")
    return np.array([rule.mask(omega * (k + 0.5) * dt, 1.0, 2.0, n, "serpenoid")
                     for k in range(steps)])


@pytest.mark.parametrize("omega", [5.0, 20.0])
def test_mask_lift_told_the_masks_ahead_is_the_offline_plan(omega: float) -> None:
    """Told the masks ahead, the graph's lift gives the heights of the offline PitchPlan
    whose raised intervals (a, b) are those of the same step masks: rise from a, descent
    ending at b, both over min(transition, (b - a) / 2)."""
    from snake_mujoco.drive import PitchPlan, raised_points, standing
    n, dt, steps, l = 16, 0.01, 150, 0.0625
    lift = Lift(h=0.005, transition=0.1)
    masks = standing(_step_masks(steps, dt, n, omega))
    raised = raised_points(masks)
    intervals = []
    for j in range(n + 1):  # the raised runs of end point j, switch times k dt
        runs, start = [], None
        for k in range(steps):
            if raised[k, j] and start is None:
                start = k * dt
            if not raised[k, j] and start is not None:
                runs.append((start, k * dt))
                start = None
        if start is not None:
            runs.append((start, steps * dt))
        intervals.append(tuple(runs))
    assert sum(len(r) for r in intervals) > 4  # lifts and touch-downs to check
    short = [b - a for runs in intervals for a, b in runs if 0 < a and b < steps * dt]
    assert min(short) < 0.2  # some lifts shorter than two transitions: halved
    offline = PitchPlan(l, lift, tuple(intervals), 0.0, steps * dt)
    graph = MaskLift(l, lift, n)
    graph.hold(masks[0])
    horizon = 2 * 10 + 1
    worst = 0.0
    for k in range(steps - horizon):
        t = k * dt
        graph.switch(t, masks[k])
        graph.anticipate(t, dt, masks[k + 1:k + 1 + horizon])
        times = t + dt * np.arange(10) / 10
        worst = max(worst, float(np.abs(graph.heights(times)[0] - offline.heights(times)[0]).max()))
    assert worst < 1e-12, worst


def test_mask_lift_falls_back_where_the_forecast_fails() -> None:
    """A descent foretold for 0.3 s that does not come (the end point stays raised) rises back
    from where it is; a grounding that was not foretold starts the descent at its step."""
    n, l = 6, 0.0625
    lift = Lift(h=0.005, transition=0.1)
    up = np.array([True, True, False, False, True, True])
    down = np.ones(n, dtype=bool)
    g = MaskLift(l, lift, n)
    g.hold(up)
    g.switch(0.0, up)
    g.anticipate(0.0, 0.01, np.array([up] * 29 + [down] * 2))  # grounded from 0.3 s
    for k in range(1, 30):
        g.switch(0.01 * k, up)
        g.anticipate(0.01 * k, 0.01, np.array([up] * (29 - k) + [down] * 2)
                     if k < 29 else np.array([up] * 3))
    z, _ = g.heights(np.array([0.295]))
    assert 0 < z[0, 3] < 0.005  # descending toward 0.3 s, as foretold
    g.switch(0.30, up)  # but still raised at 0.3 s: it rises back
    z, z_dot = g.heights(np.array([0.30, 0.35, 0.40]))
    assert z[0, 3] < 0.005 and z_dot[1, 3] > 0 and abs(z[2, 3] - 0.005) < 1e-15
    g.switch(0.5, down)  # grounded, never foretold: the causal descent from 0.5 s
    z, _ = g.heights(np.array([0.5, 0.6]))
    assert z[0, 3] == 0.005 and abs(z[1, 3]) < 1e-15
