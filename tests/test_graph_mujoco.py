"""The lockstep graph on 3D physics (simulator engine:=mujoco) against `simulate --engine
mujoco` on the same case, and the bag's measured and predicted normal forces."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from _graph_tools import CHECK, needs_graph

pytestmark = [needs_graph, pytest.mark.ros, pytest.mark.integration]

PERIODS = 0.3
# The graph's 3D run differs from the offline one by where its masks switch: at control-step
# boundaries, each step's mask read at its midpoint (the gait node's rule), where the offline
# plan (drive.PitchPlan) switches at the rule's own switch instants; the lift itself is the
# offline plan's, told the masks ahead by the rule the targets carry (control_step.MaskForecast;
# before that, a causal lift made the graph 14 % faster). Measured on this 0.377 s run: speed
# 0.946, E_yaw 0.914, E_pitch 1.003 of the offline figures. 0.12 bounds them.
TOL = 0.12


@pytest.mark.timeout(600)
def test_check_case_on_mujoco(tmp_path: Path, domain: int) -> None:
    from _graph_tools import read_bag
    from snake_bringup.launcher import run_graph
    from snake_model.engine.case import Case
    from snake_model.physics.robot import Robot
    from snake_mujoco.simulation import simulate
    s = run_graph(**CHECK, periods=PERIODS, run_dir=tmp_path / 'run', domain_id=domain,
                  timeout=500, engine='mujoco')
    assert s['clean'] and s['complete'] and s['fallback_steps'] == 0
    ref = simulate(Case(**CHECK, periods=PERIODS)).summary()
    assert abs(s['t_end'] - ref['t_end']) < 1e-9
    ratio = s['speed'] / ref['speed']
    print(f"speed graph {s['speed']:.6g} m/s, offline {ref['speed']:.6g} m/s, ratio {ratio:.4f}; "
          f"E_yaw {s['E_yaw']:.4g} / {ref['E_yaw']:.4g} J, E_pitch {s['E_pitch']:.4g} / "
          f"{ref['E_pitch']:.4g} J")
    assert abs(ratio - 1) < TOL, (s['speed'], ref['speed'])
    # E_pitch holds the pitch servos' work (eq 41 on their torques and rates), as offline
    assert s['E_pitch_work'] > 0.5 * s['E_pitch']
    for key in ('E_yaw', 'E_pitch'):
        assert abs(s[key] / ref[key] - 1) < TOL, (key, s[key], ref[key])

    msgs, _ = read_bag(s['bag'])
    r = Robot(n=16)
    weight = r.n * r.m * r.g
    measured = {int(m.step): np.asarray(m.p, float) for m in msgs['/sim/normal_forces']}
    predicted = {int(m.step): np.asarray(m.p, float)
                 for m in msgs['/sim/predicted_normal_forces']}
    solved = {int(m.step): np.asarray(m.p, float) for m in msgs['/torque/pitch_torques']}
    assert sorted(measured) == sorted(predicted) and len(measured) > 30
    last = max(measured)
    for k in measured:
        np.testing.assert_allclose(predicted[k], solved[k if k < last else k - 1], atol=1e-9)
        assert abs(predicted[k].sum() - weight) < 1e-6 * weight
    # measured: MuJoCo's contact forces, dynamic (the lifts accelerate the body), so they
    # carry the weight on average only, and differ from the prediction
    mean_sum = np.mean([p.sum() for p in measured.values()])
    assert abs(mean_sum / weight - 1) < 0.2, mean_sum / weight
    assert any(np.abs(measured[k] - predicted[k]).max() > 1e-3 * weight for k in measured)
