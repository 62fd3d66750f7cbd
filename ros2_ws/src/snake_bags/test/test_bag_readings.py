"""bag_analysis.read_run and run_figures on a synthetic run that turns and translates, starts
late and carries its energy reading: every figure is worked out by hand below.

The run: 4 links (3 joints), first sample at T0 = 2.5 s, samples every 0.25 s up to T0 + 1 s.
The head moves (1 + 0.3 s, -2 + 0.4 s) and turns theta = 2 + 3 s (through pi: unwrapped), its
orientation a full quaternion with roll 0.1 and pitch -0.2 (yaw is the z-y-x Euler yaw). The CM
moves (5 + 0.5 s, 7 + 1.2 s): 1.3 m in 1 s. Joints: tau 0.2 N m at 1.5 rad/s, pitch 0.4 N m.
The last /energy/state says E_yaw 4 J, E_pitch 1 J, E_total 5 J.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("rosbags")

from rosbags.rosbag2 import StoragePlugin, Writer  # noqa: E402
from snake_bags.bag_analysis import _yaw_of, read_run  # noqa: E402
from snake_bags.run_figures import joint_state_energy, run_figures  # noqa: E402
from test_bag_analysis import _typestore, make  # noqa: E402

T0, DT, K = 2.5, 0.25, 5  # first stamp, spacing, samples (T0 .. T0 + 1 s)
NJ = 3
TAU, PHI_DOT, TAU_HAT = 0.2, 1.5, 0.4
CY = 4.6e4 / 76.0**2
CP = 8.1e2 / 51.0**2
ROLL, PITCH = 0.1, -0.2


def quaternion(yaw: float, pitch: float, roll: float) -> tuple[float, float, float, float]:
    """q = q_z(yaw) q_y(pitch) q_x(roll), (w, x, y, z), multiplied out by hand."""
    cy, sy = math.cos(yaw / 2), math.sin(yaw / 2)
    cp, sp = math.cos(pitch / 2), math.sin(pitch / 2)
    cr, sr = math.cos(roll / 2), math.sin(roll / 2)
    return (cy * cp * cr + sy * sp * sr, cy * cp * sr - sy * sp * cr,
            cy * sp * cr + sy * cp * sr, sy * cp * cr - cy * sp * sr)


def head(s: float) -> tuple[float, float, float]:
    return 1.0 + 0.3 * s, -2.0 + 0.4 * s, 2.0 + 3.0 * s


def cm(s: float) -> tuple[float, float]:
    return 5.0 + 0.5 * s, 7.0 + 1.2 * s


def write_turning_bag(path: Path, settings: dict | None,
                      storage: StoragePlugin = StoragePlugin.MCAP, repeat: int | None = None,
                      base_odom: bool = True, cm_samples: int = K) -> Path:
    """The run of the module docstring; ``repeat``: that joint-state sample is written twice
    (the same stamp); without ``base_odom`` no head odometry; only the first ``cm_samples``
    CM samples."""
    ts = _typestore()

    def msg(kind, /, **kw):
        return make(ts, kind if "/" in kind else f"snake_msgs/msg/{kind}", **kw)

    def hdr(t):
        ns = int(round(t * 1e9))
        return msg("std_msgs/msg/Header", frame_id="world", stamp=msg(
            "builtin_interfaces/msg/Time", sec=ns // 10**9, nanosec=ns % 10**9))

    def odom(t, x, y, yaw):
        w, qx, qy, qz = quaternion(yaw, PITCH, ROLL)
        pose = msg("geometry_msgs/msg/Pose", position=msg("geometry_msgs/msg/Point", x=x, y=y),
                   orientation=msg("geometry_msgs/msg/Quaternion", w=w, x=qx, y=qy, z=qz))
        return msg("nav_msgs/msg/Odometry", header=hdr(t), child_frame_id="base",
                   pose=msg("geometry_msgs/msg/PoseWithCovariance", pose=pose))

    topics = {"/sim/joint_states": "sensor_msgs/msg/JointState",
              "/sim/base_odom": "nav_msgs/msg/Odometry", "/sim/cm_odom": "nav_msgs/msg/Odometry",
              "/energy/state": "snake_msgs/msg/EnergyState"}
    names = [f"yaw_{i}" for i in range(1, NJ + 1)] + [f"pitch_{i}" for i in range(1, NJ + 1)]
    z = np.zeros(NJ)
    with Writer(path, version=9, storage_plugin=storage) as w:
        con = {tp: w.add_connection(tp, mt, typestore=ts) for tp, mt in topics.items()}
        if settings is not None:
            w.set_custom_data("snake_run_settings", json.dumps(settings))

        def put(topic, t, m):
            w.write(con[topic], int(round(t * 1e9)), ts.serialize_cdr(m, topics[topic]))

        for k in range(K):
            s = k * DT
            t = T0 + s
            for _ in range(2 if k == repeat else 1):
                put("/sim/joint_states", t, msg(
                    "sensor_msgs/msg/JointState", header=hdr(t), name=names,
                    position=np.concatenate((z + 0.1 * k, z)),
                    velocity=np.concatenate((z + PHI_DOT, z)),
                    effort=np.concatenate((z + TAU, z + TAU_HAT))))
            if base_odom:
                put("/sim/base_odom", t, odom(t, *head(s)))
            if k < cm_samples:
                put("/sim/cm_odom", t, odom(t, *cm(s), 0.0))
            put("/energy/state", t, msg(
                "EnergyState", header=hdr(t), step=k, e_yaw=z + 4 * s / NJ, e_pitch=z + s / NJ,
                e_yaw_total=4.0 * s, e_pitch_total=1.0 * s, e_total=5.0 * s, distance=1.3 * s,
                speed=1.3 if s else 0.0,
                cm_displacement=msg("geometry_msgs/msg/Vector3", x=0.5 * s, y=1.2 * s),
                efficiency=0.26 if s else 0.0))
    return path


def test_yaw_of_a_tilted_quaternion():
    class Q:
        pass

    for yaw in (-3.0, -1.2, 0.0, 0.7, 2.9):
        q = Q()
        q.w, q.x, q.y, q.z = quaternion(yaw, PITCH, ROLL)
        assert _yaw_of(q) == pytest.approx(yaw, abs=1e-12)


@pytest.fixture(scope="module")
def motor_bag(tmp_path_factory):
    return write_turning_bag(tmp_path_factory.mktemp("motor") / "bag",
                             {"energy_reading": "motor", "complete": True})


@pytest.fixture(scope="module")
def joint_bag(tmp_path_factory):
    return write_turning_bag(tmp_path_factory.mktemp("joint") / "bag", None,
                             StoragePlugin.SQLITE3)


def test_turning_translating_run_arrays(motor_bag):
    run = read_run(motor_bag)
    s = np.arange(K) * DT
    np.testing.assert_allclose(run.t, T0 + s, atol=1e-9)
    assert run.n == NJ + 1
    np.testing.assert_allclose(run.phi, 0.1 * np.arange(K)[:, None] + np.zeros(NJ))
    np.testing.assert_allclose(run.x_h, 1.0 + 0.3 * s, atol=1e-12)
    np.testing.assert_allclose(run.y_h, -2.0 + 0.4 * s, atol=1e-12)
    np.testing.assert_allclose(run.theta_1, 2.0 + 3.0 * s, atol=1e-9)  # through pi, unwrapped
    np.testing.assert_allclose(run.cm, np.column_stack(cm(s)), atol=1e-12)
    np.testing.assert_allclose(run.cm_xy, np.column_stack(cm(s)), atol=1e-12)
    np.testing.assert_allclose(run.cm_t, T0 + s, atol=1e-9)
    np.testing.assert_allclose(run.energy.cm_displacement[-1], [0.5, 1.2, 0.0])
    assert run.complete and run.settings["energy_reading"] == "motor"


def test_figures_of_a_late_turning_run_by_hand(motor_bag):
    fig = run_figures(read_run(motor_bag))
    assert fig["t_end"] == pytest.approx(T0 + 1.0)
    assert fig["duration"] == pytest.approx(1.0)  # from the first sample, not from t = 0
    assert fig["distance"] == pytest.approx(1.3)  # |(0.5, 1.2)|
    assert fig["speed"] == pytest.approx(1.3)
    assert (fig["E_yaw"], fig["E_pitch"], fig["E_total"]) == (4.0, 1.0, 5.0)
    assert fig["E_pitch_ratio"] == pytest.approx(0.2)  # of E_total (of E_yaw it would be 0.25)
    assert fig["efficiency"] == pytest.approx(1.3 / 5.0)
    assert fig["energy_reading"] == "motor"
    assert fig["distance_monitor"] == pytest.approx(1.3)
    assert fig["speed_monitor"] == pytest.approx(1.3)
    assert fig["complete"] and fig["clean"]


def test_joint_state_energy_follows_the_runs_reading(motor_bag, joint_bag):
    # over 1 s: yaw work 0.2 * 1.5 W, yaw heat CY 0.2^2 W, pitch heat CP 0.4^2 W, per joint
    work, yaw_heat, pitch_heat = NJ * 0.3, NJ * CY * 0.04, NJ * CP * 0.16
    motor = read_run(motor_bag)
    e_yaw, e_pitch = joint_state_energy(motor)
    assert e_yaw[-1] == pytest.approx(work + yaw_heat / 76.0**2, rel=1e-12)
    assert e_pitch[-1] == pytest.approx(pitch_heat / 51.0**2, rel=1e-12)
    assert e_yaw[0] == 0.0 and e_pitch[0] == 0.0
    assert e_yaw[2] == pytest.approx((work + yaw_heat / 76.0**2) / 2, rel=1e-12)
    fig = run_figures(motor)
    assert fig["E_yaw_joint_states"] == pytest.approx(e_yaw[-1], rel=1e-15)
    assert fig["E_pitch_joint_states"] == pytest.approx(e_pitch[-1], rel=1e-15)
    joint = read_run(joint_bag)  # no settings: the joint reading
    e_yaw, e_pitch = joint_state_energy(joint)
    assert e_yaw[-1] == pytest.approx(work + yaw_heat, rel=1e-12)
    assert e_pitch[-1] == pytest.approx(pitch_heat, rel=1e-12)
    fig = run_figures(joint)
    assert fig["energy_reading"] == "joint" and not fig["complete"] and not fig["clean"]


def test_a_repeated_stamp_adds_no_energy_and_missing_odometry_is_nan(tmp_path):
    bag = write_turning_bag(tmp_path / "bag", None, repeat=2, base_odom=False, cm_samples=1)
    run = read_run(bag)
    assert run.t.size == K + 1 and run.t[2] == run.t[3]
    e_yaw, e_pitch = joint_state_energy(run)
    work, yaw_heat, pitch_heat = NJ * 0.3, NJ * CY * 0.04, NJ * CP * 0.16
    assert e_yaw[3] == e_yaw[2] == pytest.approx((work + yaw_heat) / 2, rel=1e-12)
    assert e_pitch[3] == e_pitch[2] == pytest.approx(pitch_heat / 2, rel=1e-12)
    assert e_yaw[-1] == pytest.approx(work + yaw_heat, rel=1e-12)  # the whole 1 s, once
    assert e_pitch[-1] == pytest.approx(pitch_heat, rel=1e-12)
    # no head odometry: NaN at every stamp; one CM sample: held at every stamp
    for a in (run.x_h, run.y_h, run.theta_1):
        assert a.shape == (K + 1,) and a.dtype == float and np.isnan(a).all()
    np.testing.assert_allclose(run.cm, np.tile(cm(0.0), (K + 1, 1)))
