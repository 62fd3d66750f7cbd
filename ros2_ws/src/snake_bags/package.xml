<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>snake_bags</name>
  <version>0.1.0</version>
  <description>Recording and reading runs (rosbag2, MCAP) without rclpy: the recorder, recovery, bag analysis.</description>
  <maintainer email="snake-robot-team@example.com">Snake Robot Team</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>snake_msgs</exec_depend>
  <exec_depend>snake_ros_common</exec_depend>
  <exec_depend>snake_model</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
