"""The simulator's ROS-standard robot topics: robot_description, tf_static, tf.

As robot_state_publisher and tf2_ros do it (topics.py, qos.py): the URDF of the simulated Robot
(snake_model.description.urdf) on ``robot_description`` and every fixed transform in one
message on ``tf_static`` (the fixed joint, and the pitch joints: the planar model keeps them at
0), both once and latched; on ``tf``, with every joint state, the moving frames of the state
(description.frame_poses: odom -> base_link, each yaw joint), a lifted link raised by
``lift_height``. ``publish_tf`` false leaves the joints' frames to a robot_state_publisher fed
by joint_states (odom -> base_link still goes out, tf_static has base_link -> link_1 only).
One TFMessage, filled in place; every header shares one stamp object, set once per message.
"""

from __future__ import annotations

import math

from builtin_interfaces.msg import Time
from geometry_msgs.msg import TransformStamped
from snake_model import description
from snake_ros_common.message_fields import set_stamp
from snake_ros_common.node_runner import counted_publisher
from snake_ros_common.qos import LATCHED_QOS, TF_QOS
from snake_ros_common.topics import ROBOT_DESCRIPTION, TF, TF_STATIC
from std_msgs.msg import String
from tf2_msgs.msg import TFMessage


def _transforms(frames: list[tuple[str, str]], stamp: Time) -> list[TransformStamped]:
    out = []
    for parent, child in frames:
        ts = TransformStamped(child_frame_id=child)
        ts.header.frame_id, ts.header.stamp = parent, stamp
        ts.transform.rotation.w = 1.0
        out.append(ts)
    return out


class RobotPublisher:
    """robot_description and tf_static on construction, tf per :meth:`publish`."""

    def __init__(self, node, robot, lift_height: float, all_frames: bool = True) -> None:
        self.robot, self.lift_height = robot, lift_height
        self.pubs = {t: counted_publisher(node, cls, t, qos) for t, cls, qos in (
            (ROBOT_DESCRIPTION, String, LATCHED_QOS), (TF_STATIC, TFMessage, LATCHED_QOS),
            (TF, TFMessage, TF_QOS))}
        self.pubs[ROBOT_DESCRIPTION].publish(String(data=description.urdf(robot)))
        self.pubs[TF_STATIC].publish(TFMessage(transforms=_transforms(
            description.static_frames(robot.n, joints=all_frames), Time())))
        frames = description.dynamic_frames(robot.n)
        self.stamp = Time()
        self.tf = TFMessage(transforms=_transforms(frames if all_frames else frames[:1],
                                                   self.stamp))

    def publish(self, t: float, y, grounded) -> None:
        """The frames of state y (x_h, y_h, theta_1, phi, ...) at time t under mask grounded."""
        n = self.robot.n
        z = description.link_heights(grounded, self.lift_height)
        poses = description.frame_poses(y[0], y[1], y[2], y[3:n + 2], z, self.robot.l)
        set_stamp(self.stamp, t)
        for ts, (x, yy, zz, yaw) in zip(self.tf.transforms, poses.tolist(), strict=False):
            tr, q = ts.transform.translation, ts.transform.rotation
            tr.x, tr.y, tr.z = x, yy, zz
            q.z, q.w = math.sin(0.5 * yaw), math.cos(0.5 * yaw)
        self.pubs[TF].publish(self.tf)
