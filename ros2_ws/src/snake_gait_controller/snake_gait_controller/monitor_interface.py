"""The energy monitor's ROS interface: its parameters, the topics it records (types, QoS),
and the EnergyState it publishes from a RunMonitor."""

from diagnostic_msgs.msg import DiagnosticStatus
from nav_msgs.msg import Odometry
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock as ClockMsg
from sensor_msgs.msg import JointState
from snake_bags.recorder import STORAGES
from snake_model.energy import READINGS
from snake_model.physics.robot import N_LINKS_RANGE
from snake_msgs.msg import EnergyState, GroundingMask, NormalForces, PitchTorques, YawTargets
from snake_ros_common.message_fields import to_float_seq
from snake_ros_common.parameters import Param, counts_param
from snake_ros_common.qos import COMMAND_QOS
from visualization_msgs.msg import MarkerArray

from snake_gait_controller.run_monitor import (
    RunMonitor,  # recording: deeper than the publishers' queues, so a slow write loses nothing;
)

# commands and status are transient-local (COMMAND_QOS), as published
RELIABLE = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=500,
                      reliability=ReliabilityPolicy.RELIABLE)
BEST_EFFORT = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=500,
                         reliability=ReliabilityPolicy.BEST_EFFORT)

# topic -> (python type, ROS type name, QoS): everything the run publishes
TOPICS = {
    '/clock': (ClockMsg, 'rosgraph_msgs/msg/Clock', BEST_EFFORT),
    '/gait/yaw_targets': (YawTargets, 'snake_msgs/msg/YawTargets', COMMAND_QOS),
    '/gait/grounding_mask': (GroundingMask, 'snake_msgs/msg/GroundingMask', COMMAND_QOS),
    '/torque/pitch_torques': (PitchTorques, 'snake_msgs/msg/PitchTorques', COMMAND_QOS),
    '/sim/joint_states': (JointState, 'sensor_msgs/msg/JointState', RELIABLE),
    '/sim/normal_forces': (NormalForces, 'snake_msgs/msg/NormalForces', RELIABLE),
    '/sim/base_odom': (Odometry, 'nav_msgs/msg/Odometry', RELIABLE),
    '/sim/cm_odom': (Odometry, 'nav_msgs/msg/Odometry', RELIABLE),
    '/sim/markers': (MarkerArray, 'visualization_msgs/msg/MarkerArray', RELIABLE),
    '/sim/status': (DiagnosticStatus, 'diagnostic_msgs/msg/DiagnosticStatus', COMMAND_QOS),
}
ENERGY_TOPIC, ENERGY_TYPE = '/energy/state', 'snake_msgs/msg/EnergyState'


def monitor_params() -> list[Param]:
    lo, hi = N_LINKS_RANGE
    return [
        Param('links', 16, 'number of links n', lo, hi, read_only=True),
        Param('bag_path', '', "bag directory to create (must not exist); '': no bag",
              read_only=True),
        Param('storage', 'mcap', 'bag storage plugin', choices=tuple(STORAGES), read_only=True),
        Param('energy_reading', 'joint', "eq 41's heat with the joint or the motor-side torque",
              choices=READINGS, read_only=True),
        Param('duration', 0.0, 'run length in sim seconds (0: use periods)', 0.0, 1e6,
              read_only=True),
        Param('periods', 0.0, 'run length in gait periods 2 pi/omega (0: endless)', 0.0, 1e6,
              read_only=True),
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
