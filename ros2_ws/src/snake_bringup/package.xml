<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>snake_bringup</name>
  <version>0.1.0</version>
  <description>One run of the snake graph: its parameters, node processes, private domains, the launcher and the launch file.</description>
  <maintainer email="snake-robot-team@example.com">Snake Robot Team</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>snake_sim</exec_depend>
  <exec_depend>snake_gait_controller</exec_depend>
  <exec_depend>snake_ros_common</exec_depend>
  <exec_depend>snake_model</exec_depend>
  <exec_depend>snake_bags</exec_depend>
  <exec_depend>launch</exec_depend>
  <exec_depend>launch_ros</exec_depend>
  <exec_depend>rviz2</exec_depend>
  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
