"""ros2 launch snake_bringup snake.launch.py gait:=sidewinding env:=f bag:=/tmp/run1 rviz:=true

The four nodes of the gait simulator (full ROS 2 Jazzy install with launch_ros). Arguments:
gait, alpha, omega, T, env (a..h), friction (viscous|coulomb), engine (planar|mujoco: the
simulator's physics), links, periods, control_period, mode, bag (directory to create; ''
records nothing), storage (mcap|sqlite3), and the grounding rule k_phi, lift_phase,
lift_windows (a lifting pattern; defaults: the paper's criterion of the gait; the best
pattern found for (f): the values of config/best_pattern_f.yaml as name:=value arguments),
namespace (every node and topic in it: two snakes share a domain under two namespaces) and
rviz (true: RViz2 with rviz/snake.rviz, its topics remapped into the namespace), and dds_guard
(partition, the default: the run's readers in a DDS partition of their own, so no writer outside
the run reaches them, snake_ros_common.dds_guard; none: DDS as configured).
The arguments, their defaults and ranges are the table's launch fields (snake_model.fields);
the node parameters come from graph_params.graph_params on the RunSettings they make, the
builder launcher.py uses, and are checked the same way before anything starts. The energy
monitor ends the run after ``periods`` gait periods and writes summary.json beside the bag;
the other nodes then stop.
"""

from pathlib import Path

from ament_index_python.packages import get_package_share_directory
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, EmitEvent, OpaqueFunction, RegisterEventHandler
from launch.event_handlers import OnProcessExit
from launch.events import Shutdown
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node
from snake_bringup.graph_params import (
    NODES,
    check_graph_params,
    check_namespace,
    graph_params,
    launch_arguments,
    node_remaps,
    settings_from_launch,
)
from snake_ros_common.dds_guard import run_guard
from snake_ros_common.topics import TOPICS, resolve

DECLARED = launch_arguments()  # DeclareLaunchArgument's keywords: the table's launch fields
ARGS = {a['name']: a['default_value'] for a in DECLARED}


def _nodes(context):
    a = {k: LaunchConfiguration(k).perform(context) for k in ARGS}
    settings = settings_from_launch(a)
    params = graph_params(settings, a['bag'], '')
    check_graph_params(params, settings.periods)
    ns = check_namespace(settings.namespace)
    guard, env = run_guard(settings.dds_guard, ns)
    params['energy_monitor']['dds_guard'] = guard.partition(':')[0]  # what holds
    nodes = {name: Node(package=pkg, executable=exe, name=name, namespace=ns, output='screen',
                        parameters=[params[name]], remappings=node_remaps(ns, params[name]),
                        additional_env=env)
             for name, pkg, exe in NODES}
    views = []
    if a['rviz'].lower() in ('true', '1', 'yes'):
        config = Path(get_package_share_directory('snake_bringup')) / 'rviz' / 'snake.rviz'
        views.append(Node(package='rviz2', executable='rviz2', arguments=['-d', str(config)],
                          output='screen', additional_env=env,
                          remappings=[(resolve(t), resolve(t, ns)) for t in TOPICS]
                          if ns else []))
    return [*nodes.values(), *views,
            RegisterEventHandler(OnProcessExit(target_action=nodes['energy_monitor'],
                                               on_exit=[EmitEvent(event=Shutdown())]))]


def generate_launch_description():
    return LaunchDescription(
        [DeclareLaunchArgument(**kw) for kw in DECLARED]
        + [OpaqueFunction(function=_nodes)])
