"""ros2 launch snake_gait_controller snake.launch.py gait:=sidewinding env:=f bag:=/tmp/run1

The four nodes of the gait simulator (full ROS 2 Jazzy install with launch_ros). Arguments:
gait, alpha, omega, T, env (a..h), links, periods, control_period, mode, bag (directory to
create; '' records nothing), storage (mcap|sqlite3). The energy monitor ends the run after
``periods`` gait periods and writes summary.json beside the bag; the other nodes then stop.
"""

import math

from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, EmitEvent, OpaqueFunction, RegisterEventHandler
from launch.event_handlers import OnProcessExit
from launch.events import Shutdown
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node

ARGS = {
    'gait': 'sidewinding', 'alpha': '1.0', 'omega': '5.0', 'T': '2.0', 'env': 'f',
    'links': '16', 'periods': '2.1', 'control_period': '0.01', 'mode': 'lockstep',
    'bag': '', 'storage': 'mcap',
}


def _nodes(context):
    a = {k: LaunchConfiguration(k).perform(context) for k in ARGS}
    links, dt = int(a['links']), float(a['control_period'])
    omega = float(a['omega'])
    duration = float(a['periods']) * 2.0 * math.pi / omega
    common = {'links': links}
    monitor = Node(package='snake_gait_controller', executable='energy_monitor',
                   name='energy_monitor', output='screen',
                   parameters=[{**common, 'use_sim_time': True, 'bag_path': a['bag'],
                                'storage': a['storage'], 'duration': duration}])
    wait_gait = 'simulator,torque' + (',energy_monitor' if a['bag'] else '')
    nodes = [
        monitor,
        Node(package='snake_gait_controller', executable='torque', name='torque',
             output='screen', parameters=[{**common, 'use_sim_time': True}]),
        Node(package='snake_sim', executable='simulator', name='simulator', output='screen',
             parameters=[{**common, 'env': a['env'], 'control_period': dt, 'mode': a['mode'],
                          'wait_for': 'energy_monitor' if a['bag'] else ''}]),
        Node(package='snake_gait_controller', executable='gait', name='gait', output='screen',
             parameters=[{**common, 'use_sim_time': True, 'gait': a['gait'],
                          'alpha': float(a['alpha']), 'omega': omega, 'T': float(a['T']),
                          'control_period': dt, 'mode': a['mode'], 'duration': duration,
                          'wait_for': wait_gait}]),
        RegisterEventHandler(OnProcessExit(target_action=monitor,
                                           on_exit=[EmitEvent(event=Shutdown())])),
    ]
    return nodes


def generate_launch_description():
    return LaunchDescription(
        [DeclareLaunchArgument(k, default_value=v) for k, v in ARGS.items()]
        + [OpaqueFunction(function=_nodes)])
