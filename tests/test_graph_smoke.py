"""One end-to-end run of the four-node graph (lockstep) against the offline simulation."""

import math
import os
from pathlib import Path

import pytest

pytest.importorskip('rclpy')
from rosbags.highlevel import AnyReader  # noqa: E402
from snake_bringup.launcher import RunSettings, find_executable, run_graph  # noqa: E402
from snake_model.engine.simulation import Case, simulate  # noqa: E402

CHECK = dict(gait='sidewinding', alpha=1.0, omega=5.0, c_xo=0.1, c_yo=0.5)  # env f
TOPICS = {'/clock', '/gait/yaw_targets', '/torque/pitch_torques',
          '/sim/joint_states', '/sim/normal_forces', '/sim/base_odom', '/sim/cm_odom',
          '/sim/markers', '/sim/status', '/energy/state'}


def _built() -> bool:
    try:
        find_executable('snake_sim', 'simulator')
        return True
    except FileNotFoundError:
        return False


@pytest.mark.skipif(not _built(), reason='workspace not built: run scripts/setup.sh')
@pytest.mark.timeout(240)
def test_check_case_matches_offline(tmp_path: Path) -> None:
    os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    s = run_graph(RunSettings(**CHECK), run_dir=tmp_path / 'run', timeout=180)
    ref = simulate(Case(**CHECK)).summary()
    assert s['complete'] and s['fallback_steps'] == 0
    assert math.isclose(s['t_end'], ref['t_end'], rel_tol=1e-9)
    assert s['steps'] == 264
    for key in ('speed', 'efficiency'):
        assert abs(s[key] / ref[key] - 1) < 5e-3, (key, s[key], ref[key])
    with AnyReader([Path(s['bag'])]) as reader:
        topics = {c.topic for c in reader.connections}
        n_js = sum(1 for c, _, _ in reader.messages()
                   if c.topic == '/sim/joint_states')
    assert TOPICS <= topics
    assert n_js == 265  # steps 0..263 and the closing sample at t_end
