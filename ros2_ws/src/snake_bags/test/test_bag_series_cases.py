"""bag_analysis' series readers on hand-made messages (plain objects, as rosbags deserializes
them) and its path rules on hand-made folders: the joint states by name or by position, the
energy series, the friction and link length of a run, the snake's namespace, which folder is
the bag, and the run's completeness, each worked out by hand."""

from __future__ import annotations

import math
from types import SimpleNamespace as M

import numpy as np
import pytest
from snake_bags.bag_analysis import (
    DEFAULT_HALF_LINK,
    BagError,
    Run,
    _config,
    _energy,
    _joint_states,
    _sorted,
    bag_namespace,
    resolve_bag,
)


def stamped(t: float, **fields) -> M:
    sec = int(math.floor(t))
    return M(header=M(stamp=M(sec=sec, nanosec=int(round((t - sec) * 1e9)))), **fields)


# ------------------------------------------------------------------------- joint states

def test_joint_states_by_name_in_any_order():
    """yaw_2 before yaw_1 and the pitch joints between: the columns come out yaw_1, yaw_2
    and pitch_1, pitch_2, from position, velocity and effort."""
    names = ["yaw_2", "pitch_2", "yaw_1", "pitch_1"]
    msgs = [stamped(0.5, name=names, position=[2.0, 20.0, 1.0, 10.0],
                    velocity=[0.2, 2.0, 0.1, 1.0], effort=[-2.0, -20.0, -1.0, -10.0]),
            stamped(1.25, name=names, position=[4.0, 40.0, 3.0, 30.0],
                    velocity=[0.4, 4.0, 0.3, 3.0], effort=[-4.0, -40.0, -3.0, -30.0])]
    js = _joint_states(msgs)
    np.testing.assert_array_equal(js["t"], [0.5, 1.25])
    np.testing.assert_array_equal(js["phi"], [[1.0, 2.0], [3.0, 4.0]])
    np.testing.assert_array_equal(js["phi_dot"], [[0.1, 0.2], [0.3, 0.4]])
    np.testing.assert_array_equal(js["tau"], [[-1.0, -2.0], [-3.0, -4.0]])
    np.testing.assert_array_equal(js["tau_hat"], [[-10.0, -20.0], [-30.0, -40.0]])


def test_unnamed_joints_are_yaw_then_pitch_and_short_rows_are_nan():
    msgs = [stamped(0.0, name=["a", "b", "c", "d"], position=[1.0, 2.0, 3.0, 4.0],
                    velocity=[0.0] * 4, effort=[5.0, 6.0, 7.0, 8.0]),
            stamped(1.0, name=["a", "b", "c", "d"], position=[1.0], velocity=[],
                    effort=[9.0, 9.0, 9.0, 9.0])]
    js = _joint_states(msgs)
    np.testing.assert_array_equal(js["phi"][0], [1.0, 2.0])
    np.testing.assert_array_equal(js["tau"][0], [5.0, 6.0])
    np.testing.assert_array_equal(js["tau_hat"][0], [7.0, 8.0])
    assert np.isnan(js["phi"][1]).all() and np.isnan(js["phi_dot"][1]).all()
    assert js["phi"].shape == (2, 2)
    # yaw joints only, no pitch names: tau_hat is NaN of the yaw shape
    only = [stamped(0.0, name=["yaw_1", "yaw_2", "yaw_3"], position=[1.0, 2.0, 3.0],
                    velocity=[0.0] * 3, effort=[0.0] * 3)]
    js = _joint_states(only)
    assert js["tau_hat"].shape == (1, 3) and np.isnan(js["tau_hat"]).all()
    # no names, one position each: one yaw joint
    bare = [stamped(0.0, name=[], position=[0.7], velocity=[0.1], effort=[0.2])]
    js = _joint_states(bare)
    assert js["phi"].tolist() == [[0.7]] and js["tau"].tolist() == [[0.2]]
    with pytest.raises(ValueError, match="^no /sim/joint_states messages$"):
        _joint_states([])


def test_sorted_by_stamp():
    msgs = [stamped(2.0, k=2), stamped(0.5, k=0), stamped(1.0, k=1)]
    assert [m.k for m in _sorted(msgs)] == [0, 1, 2]


# ------------------------------------------------------------------------------- energy

def test_energy_series_by_hand():
    def e(t, step, yaw, pitch, d):
        return stamped(t, step=step, e_yaw=yaw, e_pitch=pitch, e_yaw_total=sum(yaw),
                       e_pitch_total=sum(pitch), e_total=sum(yaw) + sum(pitch),
                       cm_displacement=M(x=d, y=-d, z=0.0), distance=abs(d), speed=2 * d,
                       efficiency=3 * d)
    msgs = [e(0.5, 5, [1.0, 2.0], [0.5, 0.5], 0.1), e(1.0, 10, [2.0, 4.0], [1.0], 0.3)]
    es = _energy(msgs, 2)
    np.testing.assert_array_equal(es.t, [0.5, 1.0])
    assert es.step.tolist() == [5, 10]
    np.testing.assert_array_equal(es.e_yaw, [[1.0, 2.0], [2.0, 4.0]])
    assert es.e_pitch[0].tolist() == [0.5, 0.5] and np.isnan(es.e_pitch[1]).all()  # 1 of 2
    np.testing.assert_array_equal(es.e_yaw_total, [3.0, 6.0])
    np.testing.assert_array_equal(es.e_pitch_total, [1.0, 1.0])
    np.testing.assert_array_equal(es.e_total, [4.0, 7.0])
    np.testing.assert_array_equal(es.cm_displacement, [[0.1, -0.1, 0.0], [0.3, -0.3, 0.0]])
    np.testing.assert_allclose(es.distance, [0.1, 0.3])
    np.testing.assert_allclose(es.speed, [0.2, 0.6])
    np.testing.assert_allclose(es.efficiency, [0.3, 0.9])
    empty = _energy([], 3)
    assert empty.e_yaw.shape == (0, 3) and empty.cm_displacement.shape == (0, 3)


# ----------------------------------------------------------------------- friction, link

def test_config_from_settings_then_normal_forces():
    nf = [M(c_xo=0.2, c_yo=0.6)]
    assert _config({"normal_forces": []}, {"c_xo": 0.1, "c_yo": 0.5, "l": 0.05}) == (
        0.1, 0.5, 0.05)
    # the settings win; what they lack comes from the first NormalForces
    assert _config({"normal_forces": nf}, {"c_xo": "0.15"}) == (0.15, 0.6, DEFAULT_HALF_LINK)
    # non-positive and non-numbers count as unknown
    assert _config({"normal_forces": []}, {"c_xo": 0.0, "c_yo": -1, "l": "x"}) == (
        None, None, DEFAULT_HALF_LINK)
    assert _config({"normal_forces": [M(c_xo=0.0, c_yo=float("nan"))]}, {}) == (
        None, None, DEFAULT_HALF_LINK)
    assert _config({"normal_forces": [M()]}, {"l": 0.02}) == (None, None, 0.02)
    # only the first NormalForces is read
    assert _config({"normal_forces": [M(c_xo=0.0, c_yo=0.0), M(c_xo=0.3, c_yo=0.9)]}, {}) == (
        None, None, DEFAULT_HALF_LINK)


# ---------------------------------------------------------------- namespace, bag, complete

def test_bag_namespace_of_the_joint_states():
    assert bag_namespace(["/sim/joint_states", "/energy/state"]) == ""
    assert bag_namespace(["/snake1/sim/joint_states", "/snake1/energy/state"]) == "/snake1"
    assert bag_namespace(["/energy/state"]) == ""
    with pytest.raises(BagError, match=r"^b: several snakes in one bag \(namespaces /a, /b\)$"):
        bag_namespace(["/b/sim/joint_states", "/a/sim/joint_states"], "b")


def test_resolve_bag_by_hand(tmp_path):
    bag = tmp_path / "run" / "bag"
    bag.mkdir(parents=True)
    (bag / "metadata.yaml").write_text("x")
    (bag / "bag_0.mcap").write_text("")
    assert resolve_bag(bag) == bag
    assert resolve_bag(bag / "bag_0.mcap") == bag  # a file in it
    assert resolve_bag(tmp_path / "run") == bag  # the run folder holding one bag
    with pytest.raises(BagError, match=r"nope: no such file or directory$"):
        resolve_bag(tmp_path / "nope")
    loose = tmp_path / "loose.txt"
    loose.write_text("")
    with pytest.raises(BagError, match=r"not a rosbag2 bag \(no metadata\.yaml beside it\)$"):
        resolve_bag(loose)
    two = tmp_path / "two"
    for k in ("a", "b"):
        (two / k).mkdir(parents=True)
        (two / k / "metadata.yaml").write_text("x")
    with pytest.raises(BagError, match=r"two: not a rosbag2 bag \(several bags in it\)$"):
        resolve_bag(two)
    empty = tmp_path / "empty"
    empty.mkdir()
    with pytest.raises(BagError, match=r"empty: not a rosbag2 bag \(no metadata\.yaml\)$"):
        resolve_bag(empty)
    for suffix in ("mcap", "db3"):
        cut = tmp_path / f"cut_{suffix}"
        cut.mkdir()
        (cut / f"bag_0.{suffix}").write_text("")
        with pytest.raises(BagError, match=rf"cut_{suffix}: not a rosbag2 bag \(no metadata\."
                                           rf"yaml: a recording cut short\? `recover .*cut_"
                                           rf"{suffix}` rebuilds it\)$"):
            resolve_bag(cut)


def test_a_run_is_complete_only_when_the_recorder_said_so():
    def run(settings):
        z = np.zeros(0)
        return Run("p", 4, z, z, z, z, z, z, z, z, z, z, z, z, None, settings=settings)
    assert run({"complete": True}).complete is True
    for s in ({}, {"complete": False}, {"complete": "true"}, {"complete": 1}):
        assert run(s).complete is False


# ---------------------------------------------------------------------- the typestore

def test_default_typestore_takes_the_first_prefix_with_snake_msgs(tmp_path, monkeypatch):
    """Jazzy's types plus every .msg of the first AMENT_PREFIX_PATH entry that has
    share/snake_msgs/msg (a made-up Probe type here: only that prefix's files are read), else
    the source tree's snake_msgs/msg (all four messages)."""
    from pathlib import Path

    from snake_bags import bag_analysis
    empty = tmp_path / "empty"
    (empty / "share").mkdir(parents=True)
    probe = tmp_path / "probe"
    (probe / "share" / "snake_msgs" / "msg").mkdir(parents=True)
    (probe / "share" / "snake_msgs" / "msg" / "Probe.msg").write_text("float64 x\nint32 k\n")
    later = tmp_path / "later"
    (later / "share" / "snake_msgs" / "msg").mkdir(parents=True)
    (later / "share" / "snake_msgs" / "msg" / "Later.msg").write_text("float64 y\n")
    monkeypatch.setenv("AMENT_PREFIX_PATH", f"{empty}::{probe}:{later}")
    store = bag_analysis._default_typestore()
    assert "sensor_msgs/msg/JointState" in store.fielddefs
    assert "snake_msgs/msg/Probe" in store.fielddefs
    assert "snake_msgs/msg/Later" not in store.fielddefs
    assert "snake_msgs/msg/YawTargets" not in store.fielddefs
    fields = [f[0] for f in store.fielddefs["snake_msgs/msg/Probe"][1]]
    assert fields == ["x", "k"]
    monkeypatch.setenv("AMENT_PREFIX_PATH", str(empty))
    store = bag_analysis._default_typestore()
    src = Path(bag_analysis.__file__).resolve().parents[2] / "snake_msgs" / "msg"
    want = {f"snake_msgs/msg/{f.stem}" for f in src.glob("*.msg")}
    assert len(want) == 4 and want <= set(store.fielddefs)
    monkeypatch.delenv("AMENT_PREFIX_PATH")
    assert want <= set(bag_analysis._default_typestore().fielddefs)


# ------------------------------------------------------------- written bags, both formats

@pytest.mark.parametrize("plugin", ["MCAP", "SQLITE3"])
def test_storage_counts_and_namespace_of_a_written_bag(tmp_path, plugin):
    """The synthetic bag of test_bag_analysis in either format: the storage named after the
    format, a count per topic, the root namespace."""
    from rosbags.rosbag2 import StoragePlugin
    from snake_bags.bag_analysis import read_run
    from test_bag_analysis import STEPS, write_bag
    run = read_run(write_bag(tmp_path / "bag", getattr(StoragePlugin, plugin)))
    assert run.storage == plugin.lower() and run.namespace == ""
    assert run.counts["/clock"] == STEPS + 1 and run.counts["/sim/joint_states"] == run.t.size


def test_a_folder_that_is_no_readable_bag_names_itself(tmp_path):
    from snake_bags.bag_analysis import read_run
    bad = tmp_path / "bad"
    bad.mkdir()
    (bad / "metadata.yaml").write_text("not: a: bag: [")
    with pytest.raises(BagError, match=r"bad: cannot read bag: "):
        read_run(bad)


def test_bag_namespace_names_the_bag_in_its_error():
    with pytest.raises(BagError, match=r"^bag: several snakes in one bag \(namespaces /a, /b, "
                                       r"/c\)$"):
        bag_namespace(["/a/sim/joint_states", "/b/sim/joint_states", "/c/sim/joint_states"])


def test_a_written_bag_reads_into_its_run_fields(tmp_path):
    """The synthetic bag (no settings, no friction law, YawTargets with the message's default
    lifting fields): its path, the viscous law and the default half link, the lifting pattern
    as recorded (0.0 rad, 0 windows: the message defaults), the root namespace."""
    from rosbags.rosbag2 import StoragePlugin
    from snake_bags.bag_analysis import read_run
    from test_bag_analysis import write_bag
    path = write_bag(tmp_path / "bag", StoragePlugin.MCAP)
    run = read_run(path)
    assert run.path == str(path)
    assert run.friction == "viscous" and run.l == DEFAULT_HALF_LINK
    assert run.lift_phase == 0.0 and type(run.lift_phase) is float
    assert run.lift_windows == 0 and type(run.lift_windows) is int
    assert run.namespace == "" and run.gait == "sinus_lifting"
