"""QoS of the graph's topics, shared by every node.

Commands (targets with their masks, pitch torques) are reliable and transient-local, deep
enough for the whole lookahead; state topics are reliable; /sim/status is latched; /clock is
published reliable, depth 1: it matches rclpy's TimeSource (best-effort, depth 1) and the gait,
which takes it as the simulator's progress, reliable, depth 1 (a lost progress message would
stall the lockstep loop). robot_description and tf_static are latched as
robot_state_publisher and tf2_ros' StaticTransformBroadcaster publish them (reliable, transient
local, depth 1); tf as tf2_ros' TransformBroadcaster (reliable, volatile, depth 100).
"""

from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

COMMAND_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1000,
                         reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL)
STATE_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=50,
                       reliability=ReliabilityPolicy.RELIABLE)
STATUS_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=20,
                        reliability=ReliabilityPolicy.RELIABLE,
                        durability=DurabilityPolicy.TRANSIENT_LOCAL)
CLOCK_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1,
                       reliability=ReliabilityPolicy.RELIABLE)
# progress: only the latest /clock matters. A deeper queue let the gait fall behind
# for good: one step out per message taken, so a backlog of L messages ate the whole lookahead
# and the simulator waited for every target.
PROGRESS_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1,
                          reliability=ReliabilityPolicy.RELIABLE)
LATCHED_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1,
                         reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL)
TF_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=100,
                    reliability=ReliabilityPolicy.RELIABLE)
