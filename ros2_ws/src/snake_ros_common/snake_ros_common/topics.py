"""The graph's topic table: every topic and service of a run, its name, type, QoS, publisher.

One table, read by every node, the recorder, the bag reader and the launcher. Names are
relative (REP 135 style): they resolve under the nodes' namespace, so two snakes can share one
graph; with no namespace they resolve to ``'/' + name``. ``/clock`` is absolute, as rclpy's
TimeSource subscribes to it. This module imports no rclpy (the bag reader uses it offline);
the QoS profiles themselves are in ``qos.py``, keyed by ``Topic.qos``.
"""

from dataclasses import dataclass

__all__ = ["CLOCK", "CM_ODOM", "BASE_ODOM", "ENERGY_STATE", "GROUNDING_MASK", "JOINT_STATES",
           "MARKERS", "NORMAL_FORCES", "PITCH_TORQUES", "RESET", "RUN_SETTINGS", "STATUS",
           "TOPICS", "YAW_TARGETS", "Topic", "resolve"]


@dataclass(frozen=True)
class Topic:
    """One topic of the run: relative ``name``, ROS ``type``, the ``qos`` key of
    qos.QOS, the node that publishes it, and whether the recorder keeps it."""

    name: str
    type: str
    qos: str
    publisher: str
    recorded: bool = True


CLOCK = "/clock"
YAW_TARGETS = "gait/yaw_targets"
GROUNDING_MASK = "gait/grounding_mask"
PITCH_TORQUES = "torque/pitch_torques"
JOINT_STATES = "sim/joint_states"
NORMAL_FORCES = "sim/normal_forces"
BASE_ODOM = "sim/base_odom"
CM_ODOM = "sim/cm_odom"
MARKERS = "sim/markers"
STATUS = "sim/status"
ENERGY_STATE = "energy/state"
RUN_SETTINGS = "energy/run_settings"
RESET = "sim/reset"  # service (std_srvs/srv/Trigger) of the simulator

TOPICS: dict[str, Topic] = {t.name: t for t in (
    Topic(CLOCK, "rosgraph_msgs/msg/Clock", "clock", "simulator"),
    Topic(YAW_TARGETS, "snake_msgs/msg/YawTargets", "command", "gait"),
    Topic(GROUNDING_MASK, "snake_msgs/msg/GroundingMask", "command", "gait"),
    Topic(PITCH_TORQUES, "snake_msgs/msg/PitchTorques", "command", "torque"),
    Topic(JOINT_STATES, "sensor_msgs/msg/JointState", "state", "simulator"),
    Topic(NORMAL_FORCES, "snake_msgs/msg/NormalForces", "state", "simulator"),
    Topic(BASE_ODOM, "nav_msgs/msg/Odometry", "state", "simulator"),
    Topic(CM_ODOM, "nav_msgs/msg/Odometry", "state", "simulator"),
    Topic(MARKERS, "visualization_msgs/msg/MarkerArray", "state", "simulator"),
    Topic(STATUS, "diagnostic_msgs/msg/DiagnosticStatus", "status", "simulator"),
    Topic(ENERGY_STATE, "snake_msgs/msg/EnergyState", "state", "energy_monitor"),
    Topic(RUN_SETTINGS, "std_msgs/msg/String", "state", "energy_monitor"),
)}


def resolve(name: str, namespace: str = "") -> str:
    """The fully qualified name of topic ``name`` under ``namespace`` ('' or '/': the root)."""
    if name.startswith("/"):
        return name
    ns = namespace.strip("/")
    return f"/{ns}/{name}" if ns else f"/{name}"
