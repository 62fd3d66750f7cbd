"""The graph's topic table: every topic and service of a run, its name, type, QoS, publisher.

One table, read by every node, the recorder, the bag reader and the launcher. Names are
relative (REP 135 style): they resolve under the nodes' namespace, so two snakes can share one
graph; with no namespace they resolve to ``'/' + name``. The ROS-standard names are relative too:
``robot_description``, ``joint_states`` (robot_state_publisher's), ``tf`` and ``tf_static``
(tf2's ``/tf``, ``/tf_static`` in the root namespace; under a namespace they move with it, as
navigation2's multi-robot launch remaps them, so each snake keeps its own tree and sim time).
``clock`` too: rclpy's TimeSource subscribes to ``/clock``, so a namespaced node with
use_sim_time gets ``-r /clock:=<ns>/clock`` (launcher, launch file): two lockstep snakes each
advance their own time, which one global /clock could not carry. No rclpy here (the bag reader
uses it offline);
the QoS profiles themselves are in ``qos.py``, keyed by ``Topic.qos``.
"""

from dataclasses import dataclass

__all__ = ["CLOCK", "CM_ODOM", "BASE_ODOM", "ENERGY_STATE", "JOINT_STATES",
           "MARKERS", "NORMAL_FORCES", "PREDICTED_FORCES", "PITCH_TORQUES", "RESET",
           "ROBOT_DESCRIPTION", "ROBOT_JOINT_STATES", "RUN_SETTINGS", "STATUS", "TF",
           "TF_STATIC", "TOPICS", "YAW_TARGETS", "Topic", "namespace_of", "resolve"]


@dataclass(frozen=True)
class Topic:
    """One topic of the run: relative ``name``, ROS ``type``, the ``qos`` key of
    qos.QOS, the node that publishes it, whether the recorder keeps it, and the run's nodes
    that take it in lockstep besides the energy monitor, which subscribes to every topic but
    its own (the deliveries per step of bench/bench_graph.py)."""

    name: str
    type: str
    qos: str
    publisher: str
    recorded: bool = True
    subscribers: tuple[str, ...] = ()


CLOCK = "clock"
YAW_TARGETS = "gait/yaw_targets"
PITCH_TORQUES = "torque/pitch_torques"
JOINT_STATES = "sim/joint_states"
NORMAL_FORCES = "sim/normal_forces"
# engine:=mujoco: the torque node's quasi-static p for the step, beside the measured ones
PREDICTED_FORCES = "sim/predicted_normal_forces"
BASE_ODOM = "sim/base_odom"
CM_ODOM = "sim/cm_odom"
MARKERS = "sim/markers"
STATUS = "sim/status"
ENERGY_STATE = "energy/state"
RUN_SETTINGS = "energy/run_settings"
ROBOT_DESCRIPTION = "robot_description"  # URDF, transient local (robot_state_publisher's)
ROBOT_JOINT_STATES = "joint_states"  # the URDF's joints, as robot_state_publisher reads them
TF, TF_STATIC = "tf", "tf_static"
RESET = "sim/reset"  # service (std_srvs/srv/Trigger) of the simulator

TOPICS: dict[str, Topic] = {t.name: t for t in (
    Topic(CLOCK, "rosgraph_msgs/msg/Clock", "clock", "simulator", subscribers=("gait",)),
    Topic(YAW_TARGETS, "snake_msgs/msg/YawTargets", "command", "gait",
          subscribers=("torque", "simulator")),
    Topic(PITCH_TORQUES, "snake_msgs/msg/PitchTorques", "command", "torque",
          subscribers=("simulator",)),
    Topic(JOINT_STATES, "sensor_msgs/msg/JointState", "state", "simulator"),
    Topic(NORMAL_FORCES, "snake_msgs/msg/NormalForces", "state", "simulator"),
    Topic(PREDICTED_FORCES, "snake_msgs/msg/NormalForces", "state", "simulator"),
    Topic(BASE_ODOM, "nav_msgs/msg/Odometry", "state", "simulator"),
    Topic(CM_ODOM, "nav_msgs/msg/Odometry", "state", "simulator"),
    Topic(MARKERS, "visualization_msgs/msg/MarkerArray", "state", "simulator"),
    Topic(STATUS, "diagnostic_msgs/msg/DiagnosticStatus", "status", "simulator"),
    Topic(ENERGY_STATE, "snake_msgs/msg/EnergyState", "state", "energy_monitor"),
    Topic(RUN_SETTINGS, "std_msgs/msg/String", "state", "energy_monitor"),
    Topic(ROBOT_DESCRIPTION, "std_msgs/msg/String", "latched", "simulator"),
    Topic(ROBOT_JOINT_STATES, "sensor_msgs/msg/JointState", "state", "simulator"),
    Topic(TF, "tf2_msgs/msg/TFMessage", "tf", "simulator"),
    Topic(TF_STATIC, "tf2_msgs/msg/TFMessage", "latched", "simulator"),
)}


def resolve(name: str, namespace: str = "") -> str:
    """The fully qualified name of topic ``name`` under ``namespace`` ('' or '/': the root)."""
    if name.startswith("/"):
        return name
    ns = namespace.strip("/")
    return f"/{ns}/{name}" if ns else f"/{name}"


def namespace_of(resolved: str, name: str) -> str | None:
    """The namespace ('' for the root) under which relative ``name`` resolved to ``resolved``,
    or None when it is not that topic ('/s1/sim/joint_states', 'sim/joint_states' -> '/s1')."""
    suffix = "/" + name.lstrip("/")
    if not resolved.endswith(suffix):
        return None
    ns = resolved[:-len(suffix)]
    return ns if ns == "" or ns.startswith("/") else None
