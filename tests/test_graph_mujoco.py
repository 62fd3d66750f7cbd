"""The lockstep graph on 3D physics (simulator engine:=mujoco) against `simulate --engine
mujoco` on the same case, and the bag's measured and predicted normal forces."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from _graph_tools import CHECK, needs_graph

pytestmark = [needs_graph, pytest.mark.ros, pytest.mark.integration]

PERIODS = 0.3
# The graph's 3D run differs from the offline one in one way only, by design: the mask of a
# control step arrives with that step, so the graph's lift (drive.MaskLift) starts each
# descent at the switch that grounds the end point, where the offline plan (drive.PitchPlan),
# knowing the switches ahead, ends it there. With the transition of 0.1 s on a 0.377 s run
# the lifted links stay up about a quarter of the run longer; run offline on the graph's
# stepping with the offline plan swapped in, the speed agrees within 4 % (the rest: the first
# step's pose, p of the first solve), with the causal lift it is 14 % faster. 0.25 bounds both.
TOL = 0.25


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
    assert s['E_pitch'] > 0  # the pitch servos' work (eq 41 on the actuators' torques)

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
