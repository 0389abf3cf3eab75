<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>lfo_bringup</name>
  <version>0.1.0</version>
  <description>Cell bring-up: the cell descriptions, the cell supervisor, the launch files over them and the installed config (parameters, layouts, DDS profile). It depends on every package whose nodes it starts; nothing depends on it.</description>
  <maintainer email="engineering@lfo-robotics.dev">LfO Robotics engineering</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>lfo_msgs_py</exec_depend>
  <exec_depend>lfo_primitives_ros</exec_depend>
  <exec_depend>lfo_sim_bridge</exec_depend>
  <exec_depend>lfo_vision</exec_depend>
  <exec_depend>ament_index_python</exec_depend>
  <exec_depend>launch</exec_depend>
  <exec_depend>launch_ros</exec_depend>
  <exec_depend>python3-yaml</exec_depend>

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
