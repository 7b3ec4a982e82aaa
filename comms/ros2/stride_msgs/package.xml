<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<!-- stride's telemetry and command types as a ROS 2 message package. msg/ links to comms/msg/,
     the .msg twins of comms/idl/stride_msgs.idl (tests/comms/msg_twins_test.py keeps them equal).
     Copy or link this folder into a colcon workspace's src/ and `colcon build`. -->
<package format="3">
  <name>stride_msgs</name>
  <version>0.1.0</version>
  <description>Telemetry and commands of the stride biped firmware (DDS topics rt/stride/...).</description>
  <maintainer email="stride@example.org">stride developers</maintainer>
  <license>Apache-2.0</license>

  <buildtool_depend>ament_cmake</buildtool_depend>
  <buildtool_depend>rosidl_default_generators</buildtool_depend>

  <depend>builtin_interfaces</depend>
  <depend>std_msgs</depend>

  <exec_depend>rosidl_default_runtime</exec_depend>
  <member_of_group>rosidl_interface_packages</member_of_group>

  <export>
    <build_type>ament_cmake</build_type>
  </export>
</package>
