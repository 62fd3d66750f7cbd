"""Rare shapes of a bag that the synthetic bag writer of the other bag tests does not make
(docs/mutation.md, "Not killed"): joint states with names of one or two entries, or none; bags
(written with rosbags' writer) of a namespaced snake or two, without pitch efforts in the joint
states, without CM odometry, without YawTargets or with YawTargets from before the lifting
pattern, without joint states, without message definitions. Expected values are worked by hand
from the messages written."""

from __future__ import annotations

import json
import re
import sqlite3
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest
from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.typesys import Stores, get_types_from_msg, get_typestore
from snake_bags.bag_analysis import BagError, _joint_states, read_run
from test_bag_analysis import make


def _js(names, pos, vel, eff, sec=3, nanosec=500_000_000):
    stamp = SimpleNamespace(sec=sec, nanosec=nanosec)
    return SimpleNamespace(header=SimpleNamespace(stamp=stamp), name=list(names),
                           position=list(pos), velocity=list(vel), effort=list(eff))


def test_two_unnamed_joints_are_one_yaw_and_one_pitch():
    # two names, neither yaw_<k> nor pitch_<k>: the first half (one) is yaw, the rest pitch
    got = _joint_states([_js(["a", "b"], [0.1, 0.2], [1.0, 2.0], [3.0, 4.0])])
    assert got["t"].tolist() == [3.5]
    assert got["phi"].tolist() == [[0.1]] and got["phi_dot"].tolist() == [[1.0]]
    assert got["tau"].tolist() == [[3.0]] and got["tau_hat"].tolist() == [[4.0]]


def test_one_name_means_every_position_is_yaw():
    # one name only: the joints are counted from the positions (three), all yaw; the pitch
    # indices 3..5 lie past the efforts, so the pitch efforts are unknown (NaN)
    got = _joint_states([_js(["only"], [0.1, 0.2, 0.3], [1.0, 2.0, 3.0], [4.0, 5.0, 6.0])])
    assert got["phi"].tolist() == [[0.1, 0.2, 0.3]]
    assert got["tau"].tolist() == [[4.0, 5.0, 6.0]]
    assert got["tau_hat"].shape == (1, 3) and np.isnan(got["tau_hat"]).all()


def test_no_names_and_no_positions_give_empty_series():
    # no names, no positions: no joints (empty index lists), one row per message
    got = _joint_states([_js([], [], [], []), _js([], [], [], [], sec=4, nanosec=0)])
    assert got["t"].tolist() == [3.5, 4.0]
    for key in ("phi", "phi_dot", "tau", "tau_hat"):
        assert got[key].shape == (2, 0)


# ------------------------------------------------------------- bags the other tests do not write

MSG_DIR = Path(__file__).resolve().parents[2] / "snake_msgs" / "msg"
LIFT_LINES = ("float64 lift_phase", "uint8 lift_windows")


def _typestore(old_yaw_targets: bool = False):
    """Jazzy and snake_msgs; ``old_yaw_targets``: YawTargets as it was before it carried the
    lifting pattern (no lift_phase, lift_windows)."""
    ts = get_typestore(Stores.ROS2_JAZZY)
    types = {}
    for f in sorted(MSG_DIR.glob("*.msg")):
        text = f.read_text()
        if old_yaw_targets and f.stem == "YawTargets":
            text = "\n".join(ln for ln in text.splitlines() if not ln.startswith(LIFT_LINES))
        types.update(get_types_from_msg(text, f"snake_msgs/msg/{f.stem}"))
    ts.register(types)
    return ts


class _Bag:
    """A bag written message by message: ``put(topic, type, t, **fields)``."""

    def __init__(self, path: Path, ts, storage=StoragePlugin.MCAP, custom=None):
        self.ts, self.path = ts, path
        self.w = Writer(path, version=9, storage_plugin=storage)
        self.w.open()
        if custom is not None:
            self.w.set_custom_data("snake_run_settings", json.dumps(custom))
        self.con: dict[tuple[str, str], object] = {}

    def msg(self, kind: str, /, **kw):
        return make(self.ts, kind if "/" in kind else f"snake_msgs/msg/{kind}", **kw)

    def hdr(self, t: float):
        ns = int(round(t * 1e9))
        stamp = self.msg("builtin_interfaces/msg/Time", sec=ns // 10**9, nanosec=ns % 10**9)
        return self.msg("std_msgs/msg/Header", stamp=stamp, frame_id="world")

    def put(self, topic: str, kind: str, t: float, /, stamped: bool = True, **kw) -> None:
        full = kind if "/" in kind else f"snake_msgs/msg/{kind}"
        if (topic, full) not in self.con:
            self.con[(topic, full)] = self.w.add_connection(topic, full, typestore=self.ts)
        m = self.msg(full, **({"header": self.hdr(t)} if stamped else {}), **kw)
        self.w.write(self.con[(topic, full)], int(round(t * 1e9)),
                     self.ts.serialize_cdr(m, full))

    def joint_states(self, ns: str, t: float, names, pos, eff) -> None:
        self.put(f"{ns}/sim/joint_states", "sensor_msgs/msg/JointState", t, name=names,
                 position=np.asarray(pos, float), velocity=np.zeros(len(pos)),
                 effort=np.asarray(eff, float))

    def close(self) -> Path:
        self.w.close()
        return self.path


YAW3 = ["yaw_1", "yaw_2", "yaw_3"]


def _yaw_targets(b: _Bag, topic: str, t: float, step: int, **kw) -> None:
    z = np.zeros(3)
    b.put(topic, "YawTargets", t, step=step, phi=z, phi_dot=z, phi_ddot=z, phi_hold=z,
          grounded=np.ones(4, dtype=bool), time=t, dt=0.1, **kw)


def test_a_namespaced_bag_without_pitch_efforts_cm_odometry_or_gait_name(tmp_path):
    """A snake under /snake_a: joint states with yaw joints only (the pitch efforts come from
    PitchTorques, held), no CM odometry, YawTargets whose gait is empty and whose first message
    differs from the second, settings with a friction law and a half link, and a topic on two
    connections."""
    ns = "/snake_a"
    settings = {"friction": "coulomb", "l": 0.05, "c_xo": 0.01, "c_yo": 0.02}
    b = _Bag(tmp_path / "bag", _typestore(), custom=settings)
    for k, t in enumerate((0.0, 0.05, 0.1, 0.15)):  # joint states
        b.joint_states(ns, t, YAW3, [(0.0, 0.1, 0.2, 0.3)[k], 0.2, 0.3], [1.0, 2.0, 3.0])
    z4 = np.zeros(4)
    b.put(f"{ns}/torque/pitch_torques", "PitchTorques", 0.0, step=0, phi=np.zeros(3),
          grounded=np.ones(4, dtype=bool), tau_hat=np.array([1.0, 2.0, 3.0]), n_roll=z4,
          f=z4, p=z4)
    # a PitchTorques of the wrong length (two values for three joints): not read
    b.put(f"{ns}/torque/pitch_torques", "PitchTorques", 0.05, step=1, phi=np.zeros(3),
          grounded=np.ones(4, dtype=bool), tau_hat=np.array([9.0, 9.0]), n_roll=z4, f=z4,
          p=z4)
    b.put(f"{ns}/torque/pitch_torques", "PitchTorques", 0.1, step=2, phi=np.zeros(3),
          grounded=np.ones(4, dtype=bool), tau_hat=np.array([4.0, 5.0, 6.0]), n_roll=z4,
          f=z4, p=z4)
    _yaw_targets(b, f"{ns}/gait/yaw_targets", 0.0, 0, gait="", alpha=0.5, omega=2.0,
                 t_shape=1.0, k_phi=0.3, lift_phase=0.25, lift_windows=3)
    _yaw_targets(b, f"{ns}/gait/yaw_targets", 0.1, 1, gait="sidewinding", alpha=0.7,
                 omega=3.0, t_shape=2.0, k_phi=0.4, lift_phase=0.5, lift_windows=2)
    # the markers topic on two connections (two message types), one message each
    b.put(f"{ns}/sim/markers", "visualization_msgs/msg/MarkerArray", 0.0, stamped=False)
    b.put(f"{ns}/sim/markers", "std_msgs/msg/String", 0.05, stamped=False, data="x")
    run = read_run(b.close())
    assert run.namespace == ns
    assert run.n == 4
    np.testing.assert_allclose(run.t, [0.0, 0.05, 0.1, 0.15], rtol=0, atol=1e-12)
    np.testing.assert_array_equal(run.phi, [[0.0, 0.2, 0.3], [0.1, 0.2, 0.3],
                                            [0.2, 0.2, 0.3], [0.3, 0.2, 0.3]])
    # the latest PitchTorques at or before each joint state
    np.testing.assert_array_equal(run.tau_hat, [[1.0, 2.0, 3.0], [1.0, 2.0, 3.0],
                                                [4.0, 5.0, 6.0], [4.0, 5.0, 6.0]])
    assert run.cm_t.shape == (0,) and run.cm_xy.shape == (0, 2)
    assert run.cm.shape == (4, 2) and np.isnan(run.cm).all()
    assert run.gait == "unknown"
    assert run.params == {"alpha": 0.5, "omega": 2.0, "t_shape": 1.0, "k_phi": 0.3}
    assert (run.lift_phase, run.lift_windows) == (0.25, 3)
    assert type(run.lift_phase) is float and type(run.lift_windows) is int
    assert run.friction == "coulomb" and run.l == 0.05
    assert (run.c_xo, run.c_yo) == (0.01, 0.02)
    assert run.counts[f"{ns}/sim/markers"] == 2
    assert run.counts[f"{ns}/sim/joint_states"] == 4


def test_a_bag_without_yaw_targets_has_no_gait(tmp_path):
    b = _Bag(tmp_path / "bag", _typestore())
    b.joint_states("", 0.0, YAW3 + ["pitch_1", "pitch_2", "pitch_3"],
                   [0.1, 0.2, 0.3, 0.0, 0.0, 0.0], [1.0, 2.0, 3.0, 4.0, 5.0, 6.0])
    run = read_run(b.close())
    assert run.namespace == ""
    assert run.gait == "unknown" and run.params == {}
    assert (run.lift_phase, run.lift_windows) == (None, None)
    assert run.tau_hat.tolist() == [[4.0, 5.0, 6.0]]
    assert run.friction == "viscous"  # neither the settings nor NormalForces say


def test_yaw_targets_from_before_the_lifting_pattern_read_as_the_papers_rule(tmp_path):
    """YawTargets without lift_phase and lift_windows (the bag carries that older definition):
    the paper's criterion, lift_phase 0, one window."""
    b = _Bag(tmp_path / "bag", _typestore(old_yaw_targets=True))
    b.joint_states("", 0.0, YAW3, [0.1, 0.2, 0.3], [1.0, 2.0, 3.0])
    _yaw_targets(b, "/gait/yaw_targets", 0.0, 0, gait="lateral_undulation", alpha=0.5,
                 omega=2.0, t_shape=1.0, k_phi=0.3)
    run = read_run(b.close())
    assert run.gait == "lateral_undulation"
    assert (run.lift_phase, run.lift_windows) == (0.0, 1)
    assert type(run.lift_phase) is float and type(run.lift_windows) is int


def test_two_snakes_in_one_bag_are_refused_naming_the_bag(tmp_path):
    b = _Bag(tmp_path / "bag", _typestore())
    b.joint_states("/s1", 0.0, YAW3, [0.1, 0.2, 0.3], [1.0, 2.0, 3.0])
    b.joint_states("/s2", 0.0, YAW3, [0.1, 0.2, 0.3], [1.0, 2.0, 3.0])
    path = b.close()
    with pytest.raises(BagError, match="^" + re.escape(
            f"{path}: several snakes in one bag (namespaces /s1, /s2)") + "$"):
        read_run(path)


def test_a_bag_without_joint_states_is_refused_naming_it(tmp_path):
    b = _Bag(tmp_path / "bag", _typestore())
    _yaw_targets(b, "/gait/yaw_targets", 0.0, 0, gait="sidewinding")
    path = b.close()
    with pytest.raises(BagError, match="^" + re.escape(
            f"{path}: no /sim/joint_states messages") + "$"):
        read_run(path)


def test_a_bag_that_stores_no_message_definitions_is_read_with_the_known_types(tmp_path):
    """An sqlite3 bag whose message_definitions table is empty (a bag that carries no
    definitions): the types come from Jazzy's and snake_msgs' own definitions."""
    b = _Bag(tmp_path / "bag", _typestore(), storage=StoragePlugin.SQLITE3)
    b.joint_states("", 0.0, YAW3, [0.1, 0.2, 0.3], [1.0, 2.0, 3.0])
    _yaw_targets(b, "/gait/yaw_targets", 0.0, 0, gait="sidewinding", alpha=0.5, omega=2.0,
                 t_shape=1.0, k_phi=0.3, lift_phase=0.25, lift_windows=2)
    path = b.close()
    (db,) = path.glob("*.db3")
    con = sqlite3.connect(db)
    con.execute("DELETE FROM message_definitions")
    con.commit()
    con.close()
    run = read_run(path)
    assert run.storage == "sqlite3" and run.phi.tolist() == [[0.1, 0.2, 0.3]]
    assert run.gait == "sidewinding" and (run.lift_phase, run.lift_windows) == (0.25, 2)
