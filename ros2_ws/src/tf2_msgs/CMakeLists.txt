# tf2_msgs, message only, for machines without a ROS 2 install (the PyPI wheels carry no
# tf2_msgs). TFMessage.msg has upstream's definition (ros2/geometry2, jazzy), so the type and its
# RIHS01 hash are upstream's (test: snake_ros_common/test/test_tf2_msgs_hash.py). On a full
# Jazzy install the system tf2_msgs is used: colcon build --packages-skip tf2_msgs (or
# SNAKE_USE_SYSTEM_ROS=1 bash scripts/setup.sh, and the Dockerfile, which skip it).
cmake_minimum_required(VERSION 3.8)
project(tf2_msgs)

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(geometry_msgs REQUIRED)

rosidl_generate_interfaces(${PROJECT_NAME}
  msg/TFMessage.msg
  DEPENDENCIES geometry_msgs
)

ament_export_dependencies(rosidl_default_runtime)
ament_package()
