"""ros2 launch snake_bringup snake.launch.py gait:=sidewinding env:=f bag:=/tmp/run1

The four nodes of the gait simulator (full ROS 2 Jazzy install with launch_ros). Arguments:
gait, alpha, omega, T, env (a..h), friction (viscous|coulomb), links, periods, control_period,
mode, bag (directory to create; '' records nothing), storage (mcap|sqlite3), and the grounding
rule k_phi, lift_phase, lift_windows (a lifting pattern; defaults: the paper's criterion of
the gait; the best pattern found for (f): the values of config/best_pattern_f.yaml as
name:=value arguments).
The node parameters come from graph_params.graph_params, the builder launcher.py uses, and
are checked the same way before anything starts. The energy monitor ends the run after
``periods`` gait periods and writes summary.json beside the bag; the other nodes then stop.
"""

from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, EmitEvent, OpaqueFunction, RegisterEventHandler
from launch.event_handlers import OnProcessExit
from launch.events import Shutdown
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node
from snake_bringup.graph_params import NODES, check_graph_params, graph_params
from snake_model.physics.environments import ENVIRONMENTS

ARGS = {
    'gait': 'sidewinding', 'alpha': '1.0', 'omega': '5.0', 'T': '2.0', 'env': 'f',
    'links': '16', 'periods': '2.1', 'control_period': '0.01', 'mode': 'lockstep',
    'bag': '', 'storage': 'mcap', 'k_phi': '0.0', 'lift_phase': '0.0', 'lift_windows': '1',
    'friction': 'viscous',
}


def _nodes(context):
    a = {k: LaunchConfiguration(k).perform(context) for k in ARGS}
    c_xo, c_yo = ENVIRONMENTS[a['env']]
    periods = float(a['periods'])
    params = graph_params(a['gait'], float(a['alpha']), float(a['omega']), c_xo, c_yo,
                          float(a['T']), int(a['links']), periods, float(a['control_period']),
                          a['mode'], a['bag'], '', a['storage'], k_phi=float(a['k_phi']),
                          lift_phase=float(a['lift_phase']),
                          lift_windows=int(a['lift_windows']), friction=a['friction'])
    check_graph_params(params, periods)
    nodes = {name: Node(package=pkg, executable=exe, name=name, output='screen',
                        parameters=[params[name]]) for name, pkg, exe in NODES}
    return [*nodes.values(),
            RegisterEventHandler(OnProcessExit(target_action=nodes['energy_monitor'],
                                               on_exit=[EmitEvent(event=Shutdown())]))]


def generate_launch_description():
    return LaunchDescription(
        [DeclareLaunchArgument(k, default_value=v) for k, v in ARGS.items()]
        + [OpaqueFunction(function=_nodes)])
