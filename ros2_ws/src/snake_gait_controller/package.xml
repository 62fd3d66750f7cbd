<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>snake_gait_controller</name>
  <version>0.1.0</version>
  <description>The gait, pitch-torque (quasi-static) and energy-monitor nodes, and the command-line tools under their historical names.</description>
  <maintainer email="snake-robot-team@example.com">Snake Robot Team</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>builtin_interfaces</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>visualization_msgs</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>std_srvs</exec_depend>
  <exec_depend>tf2_msgs</exec_depend>
  <depend>snake_msgs</depend>
  <exec_depend>snake_model</exec_depend>
  <exec_depend>snake_ros_common</exec_depend>
  <exec_depend>snake_bags</exec_depend>
  <exec_depend>snake_study</exec_depend>
  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
