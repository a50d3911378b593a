<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>mr_actuator_ros</name>
  <version>0.1.0</version>
  <description>Adaptive hysteresis-compensating torque control (Yadmellat and Kermani) for robot arms actuated by magneto-rheological clutches: simulated 2-DOF antagonistic arm, 1 kHz controller, PID baseline, rosbag2 MCAP recorder and analysis tools.</description>
  <maintainer email="maintainers@mr-actuator-ros.org">mr_actuator_ros maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>mr_actuator_interfaces</exec_depend> <!-- in this repository: the Calibrate action -->
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>std_srvs</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>ament_index_python</exec_depend>
  <exec_depend>ros2launch</exec_depend>
  <exec_depend>launch_xml</exec_depend>
  <exec_depend>launch_ros</exec_depend>
  <!-- rosdep keys checked against ros/rosdistro rosdep/*.yaml for ubuntu:noble (docs/rosdep.md) -->
  <exec_depend>python3-numpy</exec_depend>        <!-- apt python3-numpy (1.26.4 on noble) -->
  <exec_depend>python3-yaml</exec_depend>         <!-- apt python3-yaml -->
  <exec_depend>python3-matplotlib</exec_depend>   <!-- apt python3-matplotlib -->
  <exec_depend>python3-numba</exec_depend>        <!-- apt python3-numba; optional at run time (mr_actuator_ros/jit.py) -->
  <exec_depend>mcap-ros2-support</exec_depend>    <!-- pip mcap-ros2-support, which brings mcap, zstandard and lz4 -->

  <test_depend>python3-pytest</test_depend>
  <test_depend>urdfdom_py</test_depend>            <!-- the URDF's tests: ROS's own parser (pip urdf-parser-py) -->

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
