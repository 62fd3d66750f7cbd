<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>snake_sim</name>
  <version>0.1.0</version>
  <description>The simulator node of the snake robot: integrates the model physics one control step at a time in lockstep with the gait.</description>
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
  <exec_depend>snake_mujoco</exec_depend>  <!-- engine:=mujoco only -->
  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
