"""The energy monitor's ROS interface: its parameters, the topics it records (types, QoS),
and the EnergyState it publishes from a RunMonitor."""

from diagnostic_msgs.msg import DiagnosticStatus
from nav_msgs.msg import Odometry
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.serialization import deserialize_message
from rosgraph_msgs.msg import Clock as ClockMsg
from sensor_msgs.msg import JointState
from snake_model.spec import GAITS
from snake_msgs.msg import EnergyState, NormalForces, PitchTorques, YawTargets
from snake_ros_common.commands import Target
from snake_ros_common.message_fields import to_float_seq
from snake_ros_common.parameters import Param, counts_param, field_params
from snake_ros_common.qos import COMMAND_QOS, LATCHED_QOS
from snake_ros_common.run_checks import command_key
from snake_ros_common.topics import (
    ENERGY_STATE,
    NORMAL_FORCES,
    PITCH_TORQUES,
    YAW_TARGETS,
)
from snake_ros_common.topics import TOPICS as TABLE
from std_msgs.msg import String
from tf2_msgs.msg import TFMessage
from visualization_msgs.msg import MarkerArray

from snake_gait_controller.run_monitor import GaitSegment, RunMonitor

# recording: deeper than the publishers' queues, so a slow write loses nothing;
# commands and status are transient-local (COMMAND_QOS), as published; robot_description
# and tf_static latched (transient local, depth 1), as robot_state_publisher publishes them
RELIABLE = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=500,
                      reliability=ReliabilityPolicy.RELIABLE)
BEST_EFFORT = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=500,
                         reliability=ReliabilityPolicy.BEST_EFFORT)
_CLASSES = {'rosgraph_msgs/msg/Clock': ClockMsg, 'snake_msgs/msg/YawTargets': YawTargets,
            'snake_msgs/msg/PitchTorques': PitchTorques, 'sensor_msgs/msg/JointState': JointState,
            'snake_msgs/msg/NormalForces': NormalForces, 'nav_msgs/msg/Odometry': Odometry,
            'visualization_msgs/msg/MarkerArray': MarkerArray,
            'diagnostic_msgs/msg/DiagnosticStatus': DiagnosticStatus,
            'std_msgs/msg/String': String, 'tf2_msgs/msg/TFMessage': TFMessage}
_RECORD_QOS = {'clock': BEST_EFFORT, 'command': COMMAND_QOS, 'status': COMMAND_QOS,
               'state': RELIABLE, 'tf': RELIABLE, 'latched': LATCHED_QOS}

# topic (relative) -> (python type, ROS type name, QoS): everything the other nodes publish
TOPICS = {name: (_CLASSES[t.type], t.type, _RECORD_QOS[t.qos]) for name, t in TABLE.items()
          if t.publisher != 'energy_monitor'}
ENERGY_TOPIC, ENERGY_TYPE = ENERGY_STATE, TABLE[ENERGY_STATE].type


COMMANDS = {YAW_TARGETS: YawTargets, PITCH_TORQUES: PitchTorques}


def command_step(run: RunMonitor, topic: str, data: bytes, m=None) -> str | None:
    """A command message (raw, and ``m`` decoded when it is at hand) into the run's ledger:
    why it conflicts, or None. Infeasible pitch torques are counted (a result, as offline)."""
    m = deserialize_message(data, COMMANDS[topic]) if m is None else m
    if topic == PITCH_TORQUES:
        run.on_torques(m.step, m.status == PitchTorques.STATUS_SOLVED)
    why = run.on_command(topic, m.step, command_key(topic, m, data))
    return None if why is None else f'{why}: a second, different command; run not clean'


def feed(run: RunMonitor, topic: str, data: bytes, m=None) -> None:
    """A YawTargets, NormalForces or CM Odometry message (raw, and ``m`` decoded when it is at
    hand) into the run (ValueError, InvalidFieldError for a bad one: dropped)."""
    if topic == YAW_TARGETS:
        m = deserialize_message(data, YawTargets) if m is None else m
        seg = GaitSegment.of_targets(m)
        if run.changes_gait(seg):  # a run-time change counts only from a valid message
            Target(m, run.links, GAITS)
        run.on_targets(seg)
    elif topic == NORMAL_FORCES:
        m = deserialize_message(data, NormalForces)
        run.on_normal_forces(m.fallback, m.c_xo, m.c_yo, m.friction, m.step)
    else:
        m = deserialize_message(data, Odometry)
        st, p = m.header.stamp, m.pose.pose.position
        run.on_cm(st.sec * 1_000_000_000 + st.nanosec, p.x, p.y)


def monitor_params() -> list[Param]:
    return [
        *field_params('energy_monitor', ('links',)),
        Param('bag_path', '', "bag directory to create (must not exist); '': no bag",
              read_only=True),
        *field_params('energy_monitor', ('storage', 'energy_reading', 'duration', 'periods',
                                         'control_period', 'mode', 'dds_guard')),
        Param('summary_path', '', "summary JSON file; '': summary.json beside the bag",
              read_only=True),
        Param('drain_time', 0.3, 'wall seconds to collect in-flight messages at the end '
              '(and after SIGINT or SIGTERM, before the bag closes)',
              0.0, 60.0),
        counts_param(),
    ]


def fill_energy_state(msg: EnergyState, run: RunMonitor, stamp) -> EnergyState:
    """``msg`` set to the run's figures at the joint-state sample of ``stamp``."""
    f, (dx, dy) = run.figures(), run.displacement()
    e_yaw, e_pitch = run.energy.ledger().per_joint(run.reading)
    msg.header.stamp, msg.step = stamp, max(run.energy.samples - 1, 0)
    msg.e_yaw, msg.e_pitch = to_float_seq(e_yaw), to_float_seq(e_pitch)
    msg.e_yaw_total, msg.e_pitch_total = f.energy.E_yaw, f.energy.E_pitch
    msg.e_total = f.energy.E_total
    msg.cm_displacement.x, msg.cm_displacement.y = dx, dy
    msg.distance, msg.speed, msg.efficiency = f.distance, f.speed, f.efficiency
    return msg
