"""ros2 launch snake_gait_controller snake.launch.py [name:=value ...]

The same launch as ``ros2 launch snake_bringup snake.launch.py``, kept under this package's
name so existing launch lines stay valid; every argument is passed through.
"""

from pathlib import Path

from ament_index_python.packages import get_package_share_directory
from launch import LaunchDescription
from launch.actions import IncludeLaunchDescription
from launch.launch_description_sources import PythonLaunchDescriptionSource


def generate_launch_description():
    bringup = Path(get_package_share_directory('snake_bringup')) / 'launch' / 'snake.launch.py'
    source = PythonLaunchDescriptionSource(str(bringup))
    return LaunchDescription([IncludeLaunchDescription(source)])
