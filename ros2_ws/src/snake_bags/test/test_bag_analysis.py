"""bag_analysis, plots and the analyze CLI on small synthetic bags (MCAP and sqlite3).

The synthetic run: 16 straight links (phi = 0, theta_1 = 0) translating along x at 0.05 m/s for
1 s; every yaw joint reports torque 0.1 N m at phi_dot 2 rad/s and every pitch joint 0.5 N m,
so eq 41 gives by hand 0.1*2 + 4.6e4/76^2*0.1^2 W per yaw joint and 8.1e2/51^2*0.5^2 W per
pitch joint. Joint states and odometry come twice per 0.1 s control step, the gait topics once.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("rosbags")

from rosbags.interfaces import Nodetype  # noqa: E402
from rosbags.rosbag2 import StoragePlugin, Writer  # noqa: E402
from rosbags.typesys import Stores, get_types_from_msg, get_typestore  # noqa: E402
from snake_bags.bag_analysis import BagError, read_run  # noqa: E402
from snake_bags.run_figures import run_figures  # noqa: E402
from snake_study.cli.analyze import main  # noqa: E402
from snake_study.plots import plot_run, plot_runs_scatter  # noqa: E402

MSG_DIR = Path(__file__).resolve().parents[2] / "snake_msgs" / "msg"
N = 16
NJ = N - 1
L = 1.0 / 32.0
DT = 0.1  # control step [s]
STEPS = 10  # 1 s
V = 0.05  # CM speed [m/s]
TAU, PHI_DOT, TAU_HAT = 0.1, 2.0, 0.5
P_YAW = TAU * PHI_DOT + 4.6e4 / 76.0**2 * TAU**2  # W per yaw joint
P_PITCH = 8.1e2 / 51.0**2 * TAU_HAT**2  # W per pitch joint
E_YAW = NJ * P_YAW * STEPS * DT
E_PITCH = NJ * P_PITCH * STEPS * DT
PNG = b"\x89PNG\r\n\x1a\n"


def _typestore():
    ts = get_typestore(Stores.ROS2_JAZZY)
    types = {}
    for f in sorted(MSG_DIR.glob("*.msg")):
        types.update(get_types_from_msg(f.read_text(), f"snake_msgs/msg/{f.stem}"))
    ts.register(types)
    return ts


_NUMPY = {"bool": bool, "byte": np.uint8, "char": np.uint8, "float32": np.float32,
          "float64": np.float64, "int8": np.int8, "int16": np.int16, "int32": np.int32,
          "int64": np.int64, "uint8": np.uint8, "uint16": np.uint16, "uint32": np.uint32,
          "uint64": np.uint64}


def _default(ts, node):
    kind, arg = node
    if kind == Nodetype.BASE:
        name = arg[0]
        return "" if name in ("string", "wstring") else (False if name == "bool" else 0)
    if kind == Nodetype.NAME:
        return make(ts, arg)
    sub, length = arg
    if sub[0] == Nodetype.BASE and sub[1][0] in _NUMPY:
        return np.zeros(length if kind == Nodetype.ARRAY else 0, dtype=_NUMPY[sub[1][0]])
    return [_default(ts, sub) for _ in range(length if kind == Nodetype.ARRAY else 0)]


def make(ts, msgtype: str, /, **fields):
    """A message of ``msgtype`` with ``fields``, every other field at its default: the test
    keeps working when the message definitions grow fields."""
    for name, node in ts.fielddefs[msgtype][1]:
        if name not in fields:
            fields[name] = _default(ts, node)
    return ts.types[msgtype](**fields)


def mask_of(step: int) -> np.ndarray:
    return np.array([(i + step) % 3 != 0 for i in range(N)])


def write_bag(path: Path, storage: StoragePlugin, friction: str | None = "normal_forces",
              gait: str = "sinus_lifting", speed: float = V, tau_hat: float = TAU_HAT,
              settings: dict | None = None, hostile_mask_step: int | None = None) -> Path:
    """Write the synthetic run (see the module docstring) into the bag folder ``path``.

    ``friction``: where c_xo = 0.01, c_yo = 0.02 are recorded ("normal_forces" fields, "status"
    key/values) or None (nowhere: the fields stay 0).
    """
    ts = _typestore()

    def msg(kind: str, /, **kw):
        return make(ts, kind if "/" in kind else f"snake_msgs/msg/{kind}", **kw)

    def hdr(t: float):
        ns = int(round(t * 1e9))
        stamp = msg("builtin_interfaces/msg/Time", sec=ns // 10**9, nanosec=ns % 10**9)
        return msg("std_msgs/msg/Header", stamp=stamp, frame_id="world")

    def odom(t: float, x: float, y: float):
        pose = msg("geometry_msgs/msg/Pose", position=msg("geometry_msgs/msg/Point", x=x, y=y),
                   orientation=msg("geometry_msgs/msg/Quaternion", w=1.0))
        twist = msg("geometry_msgs/msg/Twist", linear=msg("geometry_msgs/msg/Vector3", x=speed))
        return msg("nav_msgs/msg/Odometry", header=hdr(t), child_frame_id="base",
                   pose=msg("geometry_msgs/msg/PoseWithCovariance", pose=pose),
                   twist=msg("geometry_msgs/msg/TwistWithCovariance", twist=twist))

    topics = {
        "/clock": "rosgraph_msgs/msg/Clock", "/gait/yaw_targets": "snake_msgs/msg/YawTargets",
        "/torque/pitch_torques": "snake_msgs/msg/PitchTorques",
        "/sim/joint_states": "sensor_msgs/msg/JointState",
        "/sim/normal_forces": "snake_msgs/msg/NormalForces",
        "/sim/base_odom": "nav_msgs/msg/Odometry", "/sim/cm_odom": "nav_msgs/msg/Odometry",
        "/sim/markers": "visualization_msgs/msg/MarkerArray",
        "/sim/status": "diagnostic_msgs/msg/DiagnosticStatus",
        "/energy/state": "snake_msgs/msg/EnergyState",
    }
    names = [f"yaw_{i}" for i in range(1, N)] + [f"pitch_{i}" for i in range(1, N)]
    z = np.zeros(NJ)
    p_yaw = NJ * P_YAW
    p_pitch = NJ * 8.1e2 / 51.0**2 * tau_hat**2
    nf_friction = {"c_xo": 0.01, "c_yo": 0.02} if friction == "normal_forces" else {}
    kv = [msg("diagnostic_msgs/msg/KeyValue", key=k, value=v)
          for k, v in (("c_xo", "0.01"), ("c_yo", "0.02"))] if friction == "status" else []
    with Writer(path, version=9, storage_plugin=storage) as w:
        con = {tp: w.add_connection(tp, mt, typestore=ts) for tp, mt in topics.items()}
        if settings is not None:  # as the recorder writes them at close
            w.set_custom_data("snake_run_settings", json.dumps(settings))

        def put(topic: str, t: float, m) -> None:
            w.write(con[topic], int(round(t * 1e9)), ts.serialize_cdr(m, topics[topic]))

        for k in range(STEPS + 1):
            t = k * DT
            e_total = (p_yaw + p_pitch) * t
            put("/clock", t, msg("rosgraph_msgs/msg/Clock", clock=hdr(t).stamp))
            put("/gait/yaw_targets", t, msg(
                "YawTargets", header=hdr(t), step=k, gait=gait, alpha=0.5, omega=2.0,
                t_shape=1.0, k_phi=0.3, phase=2.0 * t, phi=z, phi_dot=z + PHI_DOT, phi_ddot=z,
                phi_hold=z, time=t, dt=DT if k < STEPS else 0.0, last=k == STEPS,
                grounded=mask_of(k)))
            if k == hostile_mask_step:  # the same targets with a second, different mask
                put("/gait/yaw_targets", t, msg(
                    "YawTargets", header=hdr(t), step=k, gait=gait, alpha=0.5, omega=2.0,
                    t_shape=1.0, k_phi=0.3, phase=2.0 * t, phi=z, phi_dot=z + PHI_DOT,
                    phi_ddot=z, phi_hold=z, time=t, dt=DT if k < STEPS else 0.0,
                    last=k == STEPS, grounded=np.ones(N, dtype=bool)))
            put("/torque/pitch_torques", t, msg(
                "PitchTorques", header=hdr(t), step=k, phi=z, grounded=mask_of(k),
                tau_hat=z + tau_hat, n_roll=z, f=z, p=np.ones(N), solve_time=1e-4))
            put("/sim/normal_forces", t, msg("NormalForces", header=hdr(t), step=k,
                                             p=np.ones(N), grounded=mask_of(k), **nf_friction))
            put("/sim/markers", t, msg("visualization_msgs/msg/MarkerArray"))
            put("/sim/status", t, msg("diagnostic_msgs/msg/DiagnosticStatus", name="sim",
                                      message="ok", values=kv))
            put("/energy/state", t, msg(
                "EnergyState", header=hdr(t), step=k, e_yaw=z + P_YAW * t,
                e_pitch=z + p_pitch / NJ * t, e_yaw_total=p_yaw * t, e_pitch_total=p_pitch * t,
                e_total=e_total, distance=speed * t, speed=speed if t > 0 else 0.0,
                cm_displacement=msg("geometry_msgs/msg/Vector3", x=speed * t),
                efficiency=speed * t / e_total if t > 0 else 0.0))
        for j in range(2 * STEPS + 1):  # joint states and odometry at twice the step rate
            t = j * DT / 2
            x_h = 0.2 + speed * t
            put("/sim/joint_states", t, msg(
                "sensor_msgs/msg/JointState", header=hdr(t), name=names,
                position=np.zeros(2 * NJ), velocity=np.concatenate((z + PHI_DOT, z)),
                effort=np.concatenate((z + TAU, z + tau_hat))))
            put("/sim/base_odom", t, odom(t, x_h, -0.1))
            put("/sim/cm_odom", t, odom(t, x_h + N * L, -0.1))  # straight body along +x
    return path


@pytest.fixture(scope="module", params=[StoragePlugin.MCAP, StoragePlugin.SQLITE3],
                ids=["mcap", "sqlite3"])
def bag(request, tmp_path_factory) -> Path:
    root = tmp_path_factory.mktemp(request.param.name.lower())
    return write_bag(root / "bag", request.param)


def test_read_run_arrays(bag: Path) -> None:
    run = read_run(bag)
    K = 2 * STEPS + 1
    assert run.n == N and run.storage in ("mcap", "sqlite3")
    np.testing.assert_allclose(run.t, np.arange(K) * DT / 2, atol=1e-9)
    for a in (run.phi, run.phi_dot, run.tau, run.tau_hat):
        assert a.shape == (K, NJ)
    np.testing.assert_allclose(run.phi_dot, PHI_DOT)
    np.testing.assert_allclose(run.tau, TAU)
    np.testing.assert_allclose(run.tau_hat, TAU_HAT)
    np.testing.assert_allclose(run.x_h, 0.2 + V * run.t)
    np.testing.assert_allclose(run.y_h, -0.1)
    np.testing.assert_allclose(run.theta_1, 0.0)
    assert run.cm.shape == (K, 2)
    np.testing.assert_allclose(run.cm[:, 0], 0.2 + V * run.t + N * L)
    # the mask in effect at a joint-state stamp is the one of the step it falls in
    assert run.masks.shape == (K, N) and run.masks.dtype == bool
    for j, t in enumerate(run.t):
        np.testing.assert_array_equal(run.masks[j], mask_of(int(t / DT + 1e-6)))
    assert run.gait == "sinus_lifting"
    assert run.params == {"alpha": 0.5, "omega": 2.0, "t_shape": 1.0, "k_phi": 0.3}
    assert (run.c_xo, run.c_yo) == (0.01, 0.02)
    assert run.energy.e_total.shape == (STEPS + 1,)
    assert run.energy.e_yaw.shape == (STEPS + 1, NJ)
    assert run.counts["/sim/joint_states"] == K
    assert run.counts["/clock"] == STEPS + 1
    assert run.counts["/sim/markers"] == STEPS + 1
    assert len(run.counts) == 10  # the topics the fixture writes


def test_run_figures_hand_values(bag: Path) -> None:
    f = run_figures(read_run(bag))
    assert f["gait"] == "sinus_lifting" and f["links"] == N
    assert (f["alpha"], f["omega"], f["T"]) == (0.5, 2.0, 1.0)
    assert (f["c_xo"], f["c_yo"]) == (0.01, 0.02)
    assert f["t_end"] == pytest.approx(1.0)
    assert f["distance"] == pytest.approx(V * 1.0)
    assert f["speed"] == pytest.approx(V)
    assert f["E_yaw"] == pytest.approx(E_YAW)
    assert f["E_yaw"] == pytest.approx(15 * (0.2 + 4.6e4 / 76**2 * 0.01))
    assert f["E_pitch"] == pytest.approx(E_PITCH)
    assert f["E_total"] == pytest.approx(E_YAW + E_PITCH)
    assert f["efficiency"] == pytest.approx(V / (E_YAW + E_PITCH))
    assert f["E_pitch_ratio"] == pytest.approx(E_PITCH / (E_YAW + E_PITCH))
    assert f["E_yaw_joint_states"] == pytest.approx(E_YAW)
    assert f["E_pitch_joint_states"] == pytest.approx(E_PITCH)
    json.dumps(f)  # plain types only


def test_friction_unknown_and_run_folder(tmp_path: Path) -> None:
    write_bag(tmp_path / "run" / "bag", StoragePlugin.MCAP, friction=None)
    f = run_figures(read_run(tmp_path / "run"))  # a run folder holding one bag
    assert f["c_xo"] is None and f["c_yo"] is None
    # not guessed from a file beside the bag, which may belong to another run
    (tmp_path / "run" / "summary.json").write_text('{"c_xo": 0.5, "c_yo": 1.0}\n')
    f = run_figures(read_run(tmp_path / "run" / "bag"))
    assert f["c_xo"] is None and f["c_yo"] is None


def test_friction_not_guessed_from_status(tmp_path: Path) -> None:
    # no node publishes the friction in /sim/status: key/values there are not settings
    run = read_run(write_bag(tmp_path / "bag", StoragePlugin.SQLITE3, friction="status"))
    assert (run.c_xo, run.c_yo) == (None, None)


def test_read_run_errors(tmp_path: Path) -> None:
    with pytest.raises(BagError, match="nowhere"):
        read_run(tmp_path / "nowhere")
    (tmp_path / "empty").mkdir()
    with pytest.raises(BagError, match="empty"):
        read_run(tmp_path / "empty")
    (tmp_path / "x.txt").write_text("not a bag")
    with pytest.raises(BagError, match="x.txt"):
        read_run(tmp_path / "x.txt")


def _is_png(p: Path) -> bool:
    return p.is_file() and p.stat().st_size > 1000 and p.read_bytes()[:8] == PNG


def test_plots(bag: Path, tmp_path: Path) -> None:
    run = read_run(bag)
    assert _is_png(Path(plot_run(run, tmp_path / "run.png")))
    f = run_figures(run)
    other = dict(f, gait="sidewinding", speed=0.1, efficiency=0.005)
    out = plot_runs_scatter([f, other, dict(f, speed=0.02), dict(f, speed=float("nan"))],
                            tmp_path / "scatter.png")
    assert _is_png(Path(out))


def test_cli_table_and_json(bag: Path, capsys) -> None:
    assert main([str(bag)]) == 0
    out = capsys.readouterr().out.splitlines()
    assert len(out) == 2 and "speed[m/s]" in out[0] and "sinus_lifting" in out[1]
    assert main([str(bag), str(bag), "--json"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert len(lines) == 2
    rows = [json.loads(s) for s in lines]
    assert rows[0]["speed"] == pytest.approx(V)
    assert rows[0]["E_pitch"] == pytest.approx(E_PITCH)
    assert rows[0]["E_pitch_ratio"] == pytest.approx(E_PITCH / (E_YAW + E_PITCH))


def test_cli_unknown_friction_in_table(tmp_path: Path, capsys) -> None:
    b = write_bag(tmp_path / "bag", StoragePlugin.SQLITE3, friction=None)
    assert main([str(b)]) == 0
    assert "unknown" in capsys.readouterr().out.splitlines()[1]
    assert main([str(b), "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["c_xo"] is None


def test_cli_plot(tmp_path: Path, capsys) -> None:
    a = write_bag(tmp_path / "a" / "bag", StoragePlugin.MCAP)
    b = write_bag(tmp_path / "b" / "bag", StoragePlugin.SQLITE3, gait="sidewinding",
                  speed=0.08, tau_hat=0.2)
    assert main([str(a), "--plot"]) == 0
    assert _is_png(tmp_path / "a" / "bag_run.png")
    out = tmp_path / "plots"
    assert main([str(a), str(b), "--plot", "--out", str(out)]) == 0
    assert _is_png(out / "a_bag_run.png") and _is_png(out / "b_bag_run.png")
    assert _is_png(out / "runs_scatter.png")
    assert "wrote" in capsys.readouterr().err


@pytest.mark.parametrize("kind", ["missing", "dir", "file"])
def test_cli_errors_exit_2(tmp_path: Path, capsys, kind: str) -> None:
    p = tmp_path / "nobag"
    if kind == "dir":
        p.mkdir()
    elif kind == "file":
        p.write_text("hello")
    with pytest.raises(SystemExit) as exc:
        main([str(p)])
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and str(p) in err and err.startswith("analyze: error:")


def test_cli_sweep_delegates(monkeypatch) -> None:
    import snake_study.cli.fronts as fronts

    seen = []
    monkeypatch.setattr(fronts, "main", lambda argv=None: seen.append(list(argv)) or 0)
    assert main(["--sweep", "t.csv", "--json"]) == 0
    assert seen == [["t.csv", "--json"]]


@pytest.mark.parametrize("complete", [True, False])
def test_incomplete_run_shows_in_table_and_json(tmp_path: Path, capsys, complete) -> None:
    """A run the recorder did not mark complete never reads as one; the
    run settings come from the bag and win over the message fields."""
    b = write_bag(tmp_path / "bag", StoragePlugin.MCAP,
                  settings={"complete": complete, "energy_reading": "motor", "c_xo": 0.5,
                            "c_yo": 2.0})
    run = read_run(b)
    assert run.complete is complete and (run.c_xo, run.c_yo) == (0.5, 2.0)
    assert main([str(b), "--json"]) == 0
    out, err = capsys.readouterr()
    row = json.loads(out)
    assert row["complete"] is complete and row["energy_reading"] == "motor"
    assert ("incomplete run" in err) is not complete
    assert main([str(b)]) == 0
    table = capsys.readouterr().out.splitlines()[1]
    assert ("NO (cut short)" in table) is not complete


def test_a_bag_without_settings_is_not_complete(bag: Path, capsys) -> None:
    assert read_run(bag).complete is False
    assert main([str(bag), "--json"]) == 0
    out, err = capsys.readouterr()
    assert json.loads(out)["complete"] is False and "incomplete run" in err


def test_faults_are_the_distinct_status_errors() -> None:
    """The simulator's ERROR on /sim/status (conflicting commands refused)
    reaches the figures; rosbags gives the level byte as int or as bytes."""
    from types import SimpleNamespace as M

    from snake_bags.bag_analysis import _faults
    status = [M(level=0, message="ok"), M(level=2, message="conflicting commands refused"),
              M(level=b"\x02", message="conflicting commands refused"),
              M(level=b"\x01", message="pitch torques missing"), M(level=2, message="other")]
    assert _faults(status) == ["conflicting commands refused", "other"]


def test_a_run_with_faults_is_not_clean(bag: Path, capsys) -> None:
    from dataclasses import replace
    run = read_run(bag)  # recorded without settings: not complete, so not clean (run_checks)
    assert run.faults == ["the run was cut short: the summary is not complete"]
    assert run_figures(run)["clean"] is False
    f = run_figures(replace(run, faults=["conflicting commands refused"],
                            settings={**run.settings, "complete": True}))
    assert f["complete"] is True and f["clean"] is False
    assert f["faults"] == ["conflicting commands refused"]


CLEAN = {"complete": True, "faults": [], "mode": "lockstep", "fallback_steps": 0, "steps": 10}


def test_analyze_reads_the_faults_the_run_saw(tmp_path: Path, capsys) -> None:
    """The faults the monitor saw (a foreign publisher, a conflicting mask)
    are in the bag's settings and analyze reports them: the same run_checks definition."""
    why = "foreign publisher /hostile on /gait/yaw_targets (only gait may publish it)"
    b = write_bag(tmp_path / "bag", StoragePlugin.MCAP, settings={**CLEAN, "faults": [why]})
    run = read_run(b)
    assert run.complete and run.faults == [why]
    assert main([str(b), "--json"]) == 0
    out, err = capsys.readouterr()
    assert json.loads(out)["clean"] is False and why in err


def test_analyze_finds_a_conflicting_mask_in_the_bag(tmp_path: Path, capsys) -> None:
    b = write_bag(tmp_path / "bag", StoragePlugin.MCAP, settings=CLEAN, hostile_mask_step=4)
    run = read_run(b)
    assert run.complete and len(run.faults) == 1
    assert run.faults[0].startswith("1 conflicting /gait/yaw_targets (first at step 4)")
    assert run_figures(run)["clean"] is False
    assert read_run(write_bag(tmp_path / "ok", StoragePlugin.MCAP, settings=CLEAN)).faults == []


def test_analyze_reads_no_sample_past_the_runs_end(tmp_path: Path) -> None:
    """A free run steps on past t_end; the run is what the monitor took."""
    b = write_bag(tmp_path / "bag", StoragePlugin.MCAP, settings={**CLEAN, "t_end": 0.5})
    run = read_run(b)
    assert run.t[-1] == pytest.approx(0.5) and run_figures(run)["t_end"] == pytest.approx(0.5)


def test_analyze_lists_run_time_changes(tmp_path: Path, capsys) -> None:
    change = {"step": 40, "gait": "sidewinding", "alpha": 0.7, "omega": 2.0, "T": 1.0,
              "k_phi": 0.3}
    b = write_bag(tmp_path / "bag", StoragePlugin.MCAP, settings={**CLEAN, "changes": [change]})
    assert main([str(b)]) == 0
    assert "run-time change from step 40: gait=sidewinding, alpha=0.7" in capsys.readouterr().err
