<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>lfo_sim_bridge</name>
  <version>0.1.0</version>
  <description>Simulated cells that stand in for the hardware: physics, camera rendering, device-link emulation, /clock.</description>
  <maintainer email="engineering@lfo-robotics.dev">LfO Robotics engineering</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>lfo_msgs_py</exec_depend>
  <exec_depend>lfo_primitives_ros</exec_depend>
  <exec_depend>lfo_vision</exec_depend>
  <exec_depend>rclpy</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>std_srvs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>trajectory_msgs</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-opencv</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>

  <test_depend>python3-pytest</test_depend>
  <test_depend>python3-hypothesis</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
