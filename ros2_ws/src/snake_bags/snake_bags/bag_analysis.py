"""Read a recorded run (rosbag2, MCAP or sqlite3) into numpy arrays and compute its figures.

Pure functions on top of ``rosbags`` (no rclpy). ``read_run`` aligns every series on the
header stamps (simulation time) of ``/sim/joint_states`` and reads the run settings the
recorder wrote (metadata custom data, else the last settings message) and the simulator's
/sim/status errors (``faults``). Its figures: run_figures.py. A run whose settings do not say
``complete`` is reported as incomplete. A bag recorded under a namespace (two snakes in one
graph) is read the same: the snake's namespace is the one its ``sim/joint_states`` carries
(``Run.namespace``); a bag holding several snakes is refused, naming them.
"""

from __future__ import annotations

import json
import math
import os
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from snake_ros_common import topics
from snake_ros_common.run_checks import StepLedger, command_key, run_faults
from snake_ros_common.topics import resolve

from snake_bags.recorder import SETTINGS_KEY, SETTINGS_TOPIC

# key -> the topic's relative name (snake_ros_common.topics)
NAMES = {
    "clock": topics.CLOCK, "yaw_targets": topics.YAW_TARGETS,
    "pitch_torques": topics.PITCH_TORQUES,
    "joint_states": topics.JOINT_STATES, "normal_forces": topics.NORMAL_FORCES,
    "base_odom": topics.BASE_ODOM, "cm_odom": topics.CM_ODOM, "markers": topics.MARKERS,
    "status": topics.STATUS, "energy": topics.ENERGY_STATE, "settings": topics.RUN_SETTINGS,
}
# key -> the topic's name in a bag of a run in the root namespace
TOPICS = {k: resolve(name) for k, name in NAMES.items()}
assert TOPICS["settings"] == SETTINGS_TOPIC
_READ = ("yaw_targets", "pitch_torques", "joint_states", "normal_forces",
         "base_odom", "cm_odom", "status", "energy", "settings")
DEFAULT_HALF_LINK = 1.0 / 32.0  # Robot().l (snake_model.physics.robot), when the bag does not say


class BagError(ValueError):
    """The path is not a readable bag of a snake run; the message names the path."""


@dataclass
class EnergySeries:
    """The ``/energy/state`` messages as arrays (M samples)."""

    t: np.ndarray
    step: np.ndarray
    e_yaw: np.ndarray  # (M, n-1) cumulative per joint [J]
    e_pitch: np.ndarray  # (M, n-1) [J]
    e_yaw_total: np.ndarray
    e_pitch_total: np.ndarray
    e_total: np.ndarray
    cm_displacement: np.ndarray  # (M, 3) [m]
    distance: np.ndarray
    speed: np.ndarray
    efficiency: np.ndarray


@dataclass
class Run:
    """One recorded run, every (K,) series on the joint-state stamps ``t`` [s]."""

    path: str
    n: int  # links
    t: np.ndarray
    phi: np.ndarray  # (K, n-1) yaw angles [rad]
    phi_dot: np.ndarray  # (K, n-1) [rad/s]
    tau: np.ndarray  # (K, n-1) yaw torques [N m]
    tau_hat: np.ndarray  # (K, n-1) pitch torques [N m]
    x_h: np.ndarray  # head position [m]
    y_h: np.ndarray
    theta_1: np.ndarray  # head link orientation [rad], unwrapped
    cm: np.ndarray  # (K, 2) CM interpolated onto t [m]
    masks: np.ndarray  # (K, n) bool, the grounding mask in effect at t
    cm_t: np.ndarray  # stamps of /sim/cm_odom as recorded [s]
    cm_xy: np.ndarray  # (C, 2) the recorded CM [m]
    energy: EnergySeries
    gait: str = "unknown"
    params: dict[str, float] = field(default_factory=dict)  # alpha, omega, t_shape, k_phi
    lift_phase: float | None = None  # the lifting pattern of the first YawTargets (None: none)
    lift_windows: int | None = None
    c_xo: float | None = None
    c_yo: float | None = None
    friction: str = "viscous"  # the friction law (bags from before it was recorded: viscous)
    l: float = DEFAULT_HALF_LINK  # half link length [m]
    counts: dict[str, int] = field(default_factory=dict)  # messages per topic
    storage: str = ""
    settings: dict[str, Any] = field(default_factory=dict)  # as the recorder wrote them
    # why the run is not clean (run_checks.run_faults: what the monitor saw, as the bag's
    # settings say, /sim/status errors, conflicting commands in the bag); [] when clean
    faults: list[str] = field(default_factory=list)
    namespace: str = ""  # the snake's ROS namespace ('' : the root)

    @property
    def complete(self) -> bool:
        """True only when the recorder said the run reached its end."""
        return self.settings.get("complete") is True


# --------------------------------------------------------------------------- reading


def _stamp(msg: Any) -> float:
    s = msg.header.stamp
    return float(s.sec) + 1e-9 * float(s.nanosec)


def _yaw_of(q: Any) -> float:
    return math.atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))


def resolve_bag(bag_path: str | os.PathLike[str]) -> Path:
    """The rosbag2 folder for ``bag_path``: a bag folder, a file in one, or a run folder
    holding exactly one bag. Raises BagError naming the path otherwise."""
    p = Path(bag_path)
    if not p.exists():
        raise BagError(f"{bag_path}: no such file or directory")
    if p.is_file():
        if (p.parent / "metadata.yaml").is_file():
            return p.parent
        raise BagError(f"{bag_path}: not a rosbag2 bag (no metadata.yaml beside it)")
    if (p / "metadata.yaml").is_file():
        return p
    subs = [d for d in sorted(p.iterdir()) if (d / "metadata.yaml").is_file()]
    if len(subs) == 1:
        return subs[0]
    why = "several bags in it" if subs else "no metadata.yaml"
    if not subs and (any(p.glob("*.mcap")) or any(p.glob("*.db3"))):
        why += f": a recording cut short? `recover {bag_path}` rebuilds it"
    raise BagError(f"{bag_path}: not a rosbag2 bag ({why})")


def _default_typestore() -> Any:
    """Jazzy types plus snake_msgs from an ament prefix or the source tree, for bags that do
    not carry their definitions (AnyReader prefers those a bag carries)."""
    from rosbags.typesys import Stores, get_types_from_msg, get_typestore

    store = get_typestore(Stores.ROS2_JAZZY)
    dirs = [Path(p) / "share" / "snake_msgs" / "msg"
            for p in os.environ.get("AMENT_PREFIX_PATH", "").split(os.pathsep) if p]
    dirs.append(Path(__file__).resolve().parents[2] / "snake_msgs" / "msg")
    for d in dirs:
        files = sorted(d.glob("*.msg")) if d.is_dir() else []
        if files:
            types: dict[str, Any] = {}
            for f in files:
                types.update(get_types_from_msg(f.read_text(), f"snake_msgs/msg/{f.stem}"))
            store.register(types)
            break
    return store


_COMMANDS = ("yaw_targets", "pitch_torques")


def _read_messages(bag: Path) -> tuple[dict[str, list[Any]], dict[str, int], str,
                                       dict[str, Any], StepLedger, str]:
    from rosbags.highlevel import AnyReader

    out: dict[str, list[Any]] = {k: [] for k in _READ}
    counts: dict[str, int] = {}
    ledger = StepLedger(keep=10**9)  # the same conflict check as the monitor's, on the bytes
    try:
        with AnyReader([bag], default_typestore=_default_typestore()) as reader:
            for c in reader.connections:
                counts[c.topic] = counts.get(c.topic, 0) + int(c.msgcount)
            ns = bag_namespace(counts, bag)
            want = {resolve(NAMES[k], ns): k for k in _READ}
            conns = [c for c in reader.connections if c.topic in want]
            for c, _t, raw in reader.messages(connections=conns):
                msg = reader.deserialize(raw, c.msgtype)
                out[want[c.topic]].append(msg)
                if want[c.topic] in _COMMANDS:
                    ledger.add(c.topic, int(msg.step), command_key(c.topic, msg, raw))
            storage = "mcap" if any(bag.glob("*.mcap")) else "sqlite3"
            custom = [getattr(getattr(getattr(r, "storage", None), "metadata", None), "custom",
                              None) for r in reader.readers]
    except BagError:
        raise
    except Exception as exc:  # rosbags raises several unrelated types for a bad bag
        raise BagError(f"{bag}: cannot read bag: {exc}") from exc
    return out, counts, storage, _settings(custom, out["settings"]), ledger, ns


def bag_namespace(topic_names, bag: Any = "bag") -> str:
    """The namespace of the one snake whose ``sim/joint_states`` is among ``topic_names`` ('':
    the root, also when none is); BagError when there are several."""
    found = sorted({ns for t in topic_names
                    if (ns := topics.namespace_of(t, topics.JOINT_STATES)) is not None})
    if len(found) > 1:
        raise BagError(f"{bag}: several snakes in one bag (namespaces {', '.join(found)})")
    return found[0] if found else ""


def _settings(custom: list[dict[str, str] | None], msgs: list[Any]) -> dict[str, Any]:
    """The run settings: metadata.yaml's custom data (written at close), else the last
    settings message (a bag cut short and recovered); {} for bags recorded without them."""
    texts = [c[SETTINGS_KEY] for c in custom if c and SETTINGS_KEY in c]
    texts = texts or [m.data for m in msgs[-1:]]
    for text in texts:
        try:
            obj = json.loads(text)
        except ValueError:
            continue
        if isinstance(obj, dict):
            return obj
    return {}


def _joint_index(names: list[str], prefix: str) -> list[int]:
    idx = [(int(m.group(1)), i) for i, nm in enumerate(names)
           if (m := re.fullmatch(rf"{prefix}_(\d+)", nm))]
    return [i for _, i in sorted(idx)]


def _held(t_src: np.ndarray, t: np.ndarray) -> np.ndarray:
    """Index of the latest source sample at or before each t (the first one before it)."""
    k = np.searchsorted(t_src, t + 1e-9, side="right") - 1
    return np.clip(k, 0, max(t_src.size - 1, 0))


def _sorted(msgs: list[Any]) -> list[Any]:
    return sorted(msgs, key=_stamp)


def _joint_states(msgs: list[Any]) -> dict[str, np.ndarray]:
    if not msgs:
        raise ValueError("no /sim/joint_states messages")
    names = list(msgs[0].name)
    yaw, pitch = _joint_index(names, "yaw"), _joint_index(names, "pitch")
    if not yaw:  # unnamed joints: the first half are yaw, the rest pitch
        half = len(names) // 2 if len(names) > 1 else len(msgs[0].position)
        yaw, pitch = list(range(half)), list(range(half, 2 * half))

    def take(attr: str, idx: list[int]) -> np.ndarray:
        rows = []
        for m in msgs:
            v = np.asarray(getattr(m, attr), dtype=float)
            rows.append(v[idx] if v.size > max(idx, default=-1) else np.full(len(idx), np.nan))
        return np.array(rows).reshape(len(msgs), len(idx))

    return {"t": np.array([_stamp(m) for m in msgs]), "phi": take("position", yaw),
            "phi_dot": take("velocity", yaw), "tau": take("effort", yaw),
            "tau_hat": take("effort", pitch) if pitch else np.full((len(msgs), len(yaw)), np.nan)}


def _odom(msgs: list[Any]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    t = np.array([_stamp(m) for m in msgs])
    xy = np.array([[m.pose.pose.position.x, m.pose.pose.position.y] for m in msgs]).reshape(-1, 2)
    yaw = np.unwrap(np.array([_yaw_of(m.pose.pose.orientation) for m in msgs]))
    return t, xy, yaw


def _interp(t: np.ndarray, t_src: np.ndarray, v: np.ndarray) -> np.ndarray:
    if t_src.size == 0:
        return np.full(t.shape, np.nan)
    return np.interp(t, t_src, v)


def _energy(msgs: list[Any], nj: int) -> EnergySeries:
    def vec(m: Any, attr: str) -> np.ndarray:
        v = np.asarray(getattr(m, attr), dtype=float)
        return v if v.size == nj else np.full(nj, np.nan)

    def col(attr: str) -> np.ndarray:
        return np.array([float(getattr(m, attr)) for m in msgs])

    d = [m.cm_displacement for m in msgs]
    return EnergySeries(
        t=np.array([_stamp(m) for m in msgs]), step=np.array([int(m.step) for m in msgs]),
        e_yaw=np.array([vec(m, "e_yaw") for m in msgs]).reshape(-1, nj),
        e_pitch=np.array([vec(m, "e_pitch") for m in msgs]).reshape(-1, nj),
        e_yaw_total=col("e_yaw_total"), e_pitch_total=col("e_pitch_total"),
        e_total=col("e_total"),
        cm_displacement=np.array([[v.x, v.y, v.z] for v in d]).reshape(-1, 3),
        distance=col("distance"), speed=col("speed"), efficiency=col("efficiency"))


def _masks(out: dict[str, list[Any]], t: np.ndarray, n: int) -> np.ndarray:
    # the commanded mask (YawTargets.grounded; bags from before it travelled there: the contact)
    for key in ("yaw_targets", "normal_forces", "pitch_torques"):
        msgs = [m for m in _sorted(out[key]) if len(getattr(m, "grounded", ())) == n]
        if msgs:
            src = np.array([np.asarray(m.grounded, dtype=bool) for m in msgs])
            return src[_held(np.array([_stamp(m) for m in msgs]), t)]
    return np.ones((t.size, n), dtype=bool)


def _as_float(v: Any) -> float | None:
    try:
        f = float(v)
    except (TypeError, ValueError):
        return None
    return f if math.isfinite(f) else None


def _config(out: dict[str, list[Any]], settings: dict[str, Any]
            ) -> tuple[float | None, float | None, float]:
    """c_xo, c_yo and the half link length: the run settings the recorder wrote, else (bags
    recorded before it wrote settings) the friction echoed in the recorded NormalForces; None
    (unknown) where neither says. Non-positive values count as unknown."""
    found = {k: settings[k] for k in ("c_xo", "c_yo", "l") if (_as_float(settings.get(k)) or 0) > 0}
    for m in out["normal_forces"][:1]:
        for k in ("c_xo", "c_yo"):
            if (_as_float(getattr(m, k, None)) or 0.0) > 0:
                found.setdefault(k, getattr(m, k))
    l = _as_float(found.get("l"))
    return (_as_float(found.get("c_xo")), _as_float(found.get("c_yo")),
            l if l is not None and l > 0 else DEFAULT_HALF_LINK)


def _law(out: dict[str, list[Any]], settings: dict[str, Any]) -> str:
    """The friction law: the run settings', else the one echoed in the recorded NormalForces,
    else (bags from before either carried it) the paper's viscous law."""
    law = settings.get("friction")
    for m in out["normal_forces"][:1]:
        law = law or getattr(m, "friction", None)
    return str(law) if law else "viscous"


def read_run(bag_path: str | os.PathLike[str]) -> Run:
    """Read a snake run's bag into a :class:`Run` (raises BagError naming the path)."""
    bag = resolve_bag(bag_path)
    out, counts, storage, settings, ledger, ns = _read_messages(bag)
    t_end = _as_float(settings.get("t_end"))
    if t_end is not None:  # a free run steps on past its end: the run is what the monitor took
        for key in ("joint_states", "cm_odom", "base_odom", "energy"):
            out[key] = [m for m in out[key] if _stamp(m) <= t_end + 1e-9]
    try:
        js = _joint_states(_sorted(out["joint_states"]))
    except ValueError as exc:
        raise BagError(f"{bag_path}: {exc}") from None
    t = js["t"]
    nj = js["phi"].shape[1]
    n = nj + 1
    base = _sorted(out["base_odom"])
    bt, bxy, byaw = _odom(base) if base else (np.empty(0), np.empty((0, 2)), np.empty(0))
    cms = _sorted(out["cm_odom"])
    ct, cxy, _ = _odom(cms) if cms else (np.empty(0), np.empty((0, 2)), np.empty(0))
    cm = np.column_stack([_interp(t, ct, cxy[:, 0]), _interp(t, ct, cxy[:, 1])])
    tau_hat = js["tau_hat"]
    pts = [m for m in _sorted(out["pitch_torques"]) if len(m.tau_hat) == nj]
    if np.isnan(tau_hat).all() and pts:  # no pitch efforts in the joint states
        src = np.array([np.asarray(m.tau_hat, dtype=float) for m in pts])
        tau_hat = src[_held(np.array([_stamp(m) for m in pts]), t)]
    gait, params, lift = "unknown", {}, (None, None)
    yts = _sorted(out["yaw_targets"])
    if yts:
        y0 = yts[0]
        gait = str(y0.gait) or "unknown"
        params = {k: float(getattr(y0, k)) for k in ("alpha", "omega", "t_shape", "k_phi")}
        # the lifting pattern (bags recorded before YawTargets carried it: the paper's rule)
        lift = float(getattr(y0, "lift_phase", 0.0)), int(getattr(y0, "lift_windows", 1))
    c_xo, c_yo, l = _config(out, settings)
    return Run(
        path=str(bag), n=n, t=t, phi=js["phi"], phi_dot=js["phi_dot"], tau=js["tau"],
        tau_hat=tau_hat, x_h=_interp(t, bt, bxy[:, 0]), y_h=_interp(t, bt, bxy[:, 1]),
        theta_1=_interp(t, bt, byaw), cm=cm, masks=_masks(out, t, n), cm_t=ct, cm_xy=cxy,
        energy=_energy(_sorted(out["energy"]), nj), gait=gait, params=params,
        lift_phase=lift[0], lift_windows=lift[1],
        c_xo=c_xo, c_yo=c_yo, friction=_law(out, settings), l=l, counts=counts,
        storage=storage, settings=settings,
        faults=run_faults({**settings, "faults": [*(settings.get("faults") or []),
                                                   *_faults(out["status"]), *ledger.faults()]}),
        namespace=ns)


def _faults(status: list[Any]) -> list[str]:
    """The distinct /sim/status messages at level ERROR (rosbags gives a byte as int or bytes),
    e.g. the simulator's refusal of conflicting commands or of a foreign publisher."""
    level = [m.level if isinstance(m.level, int) else m.level[0] for m in status]
    return list(dict.fromkeys(str(m.message) for m, lv in zip(status, level, strict=True)
                              if lv == 2))


# --------------------------------------------------------------------------- figures
