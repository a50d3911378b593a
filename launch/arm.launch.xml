<!-- The whole simulated arm: arm_sim, torque_controller (both in one process, arm_composed, in
     lockstep unless composition:=separate), a torque_reference for joint 1 when a scenario is named, and a
     bag_recorder with record:=true. Every name is relative: inside a
     <push_ros_namespace> (or with __ns) the whole arm moves; /clock (lockstep) stays global.
       ros2 launch mr_actuator_ros arm.launch.xml controller:=pid scenario:=2dof_sine_5hz record:=true -->
<launch>
  <arg name="controller" default="adaptive" description="torque loops: adaptive (paper sec. IV) or pid (load-cell feedback)"/>
  <arg name="scenario" default="2dof_sine_1hz" description="reference of config/scenarios.yaml streamed on joint 1; empty: no reference (publish your own setpoints)"/>
  <arg name="timing" default="lockstep" description="lockstep: simulated time, arm_sim waits for every step's commands (deterministic); realtime: wall clocks, as hardware"/>
  <arg name="record" default="false" description="true: record the arm's topics with bag_recorder"/>
  <arg name="bag" default="" description="bag directory for record:=true; empty: rosbag2_DATE-TIME in the working directory"/>
  <arg name="joint2_reference" default="false" description="true: a second torque_reference streams the scenario's joint-2 reference (2dof_free_swing, with plant_mode:=free calibration:=none); false: the controller holds joint 2 at 0 N*m"/>
  <arg name="plant_mode" default="blocked" description="arm_sim mode: blocked (outputs on load cells, the paper's experiments) or free (the arm moves)"/>
  <arg name="calibration" default="auto" description="auto: the controller calibrates first (calibrate_at_start, 73.5 s with the outputs blocked) and the reference starts after it; none: the datasheet curve, raw Hall readings; or a calibration YAML (of the ~/calibrate action or mr_arm calibrate)"/>
  <arg name="params_file" default="$(find-pkg-share mr_actuator_ros)/config/arm_params.yaml" description="ROS 2 params file for all four nodes (the shipped defaults: config/arm_params.yaml)"/>
  <arg name="composition" default="auto" description="auto: composed in lockstep, separate in realtime; composed: arm_sim and torque_controller as two nodes of one process (arm_composed); separate: one process each (as with a hardware driver in place of arm_sim)"/>
  <arg name="robot_state_publisher" default="false" description="true: start robot_state_publisher (apt ros-jazzy-robot-state-publisher) on the shipped urdf/mr_arm.urdf, for /tf; it then publishes robot_description instead of arm_sim"/>

  <let name="composed" value="$(eval '\'$(var composition)\' == \'composed\' or \'$(var composition)\' == \'auto\' and \'$(var timing)\' == \'lockstep\'')"/>
  <!-- simulated time follows timing, and so does the controller's deployment (its gains' defaults, unless given) -->
  <let name="use_sim_time" value="$(eval '\'$(var timing)\' == \'lockstep\'')"/>
  <let name="n_rec" value="$(eval '1 if \'$(var record)\' == \'true\' else 0')"/>
  <let name="n_sim" value="$(eval '1 if \'$(var timing)\' == \'lockstep\' else 0')"/>
  <let name="cal_auto" value="$(eval '\'$(var calibration)\' == \'auto\'')"/>
  <let name="calibration_file" value="$(eval '\'\' if \'$(var calibration)\' == \'none\' or \'$(var calibration)\' == \'auto\' else \'$(var calibration)\'')"/>
  <let name="n_ref1" value="$(eval '0 if \'$(var scenario)\' == \'\' else 1')"/>
  <let name="n_ref" value="$(eval '$(var n_ref1) * 2 if \'$(var joint2_reference)\' in [\'true\', \'True\', \'TRUE\', \'1\'] else $(var n_ref1)')"/>
  <!-- arm_sim reads the setpoint streams before step 0 unless they begin after a calibration -->
  <let name="n_sim_streams" value="$(eval '0 if $(var cal_auto) else $(var n_ref)')"/>
  <!-- Fast DDS writer heartbeats every 50 ms (reliable repair at 1 kHz), unless the user set a profile -->
  <set_env name="FASTRTPS_DEFAULT_PROFILES_FILE" value="$(env FASTRTPS_DEFAULT_PROFILES_FILE '$(find-pkg-share mr_actuator_ros)/config/fastdds_profiles.xml')"/>

  <node pkg="mr_actuator_ros" exec="torque_controller" name="torque_controller" output="screen" unless="$(var composed)">
    <param from="$(var params_file)"/>
    <param name="use_sim_time" value="$(var use_sim_time)"/>
    <param name="mode" value="$(var controller)"/>
    <param name="calibration_file" value="$(var calibration_file)"/>
    <!-- auto: calibrate at step 0, with arm_sim's mode as the outputs' state; then wait for the reference -->
    <param name="calibrate_at_start" value="$(var cal_auto)"/>
    <param name="outputs" value="$(var plant_mode)"/>
    <!-- lockstep: every step waits for the streams' setpoints (from step 0, or after the calibration) -->
    <param name="await_setpoint_streams" value="$(var n_ref)"/>
  </node>
  <node pkg="mr_actuator_ros" exec="bag_recorder" name="bag_recorder" output="screen" if="$(var record)">
    <param from="$(var params_file)"/>
    <param name="use_sim_time" value="$(var use_sim_time)"/>
    <param name="output" value="$(var bag)"/>
    <param name="scenario" value="$(var scenario)"/>
  </node>
  <node pkg="mr_actuator_ros" exec="torque_reference" name="torque_reference" output="screen" unless="$(eval '\'$(var scenario)\' == \'\'')">
    <param from="$(var params_file)"/>
    <param name="use_sim_time" value="$(var use_sim_time)"/>
    <param name="scenario" value="$(var scenario)"/>
    <param name="joint" value="joint1"/>
    <param name="start_after_calibration" value="$(var cal_auto)"/>
    <!-- the controller, the recorder, and in lockstep arm_sim (it starts once the stream has) -->
    <param name="wait_for_subscribers" value="$(eval '1 + $(var n_rec) + $(var n_sim) * $(var n_sim_streams)')"/>
  </node>
  <node pkg="mr_actuator_ros" exec="torque_reference" name="torque_reference_joint2" output="screen" if="$(eval '$(var n_ref) == 2')">
    <param from="$(var params_file)"/>
    <param name="use_sim_time" value="$(var use_sim_time)"/>
    <param name="scenario" value="$(var scenario)"/>
    <param name="joint" value="joint2"/>
    <param name="start_after_calibration" value="$(var cal_auto)"/>
    <!-- the controller, the recorder, and in lockstep arm_sim (it starts once the stream has) -->
    <param name="wait_for_subscribers" value="$(eval '1 + $(var n_rec) + $(var n_sim) * $(var n_sim_streams)')"/>
  </node>
  <node pkg="mr_actuator_ros" exec="arm_sim" name="arm_sim" output="screen" unless="$(var composed)">
    <param from="$(var params_file)"/>
    <param name="timing" value="$(var timing)"/>
    <param name="mode" value="$(var plant_mode)"/>
    <param name="wait_for_subscribers" value="$(eval '1 + $(var n_rec)')"/>
    <param name="wait_for_recorders" value="$(var n_rec)"/>
    <param name="wait_for_clock_subscribers" value="$(eval '1 + $(var n_rec) + $(var n_ref)')"/>
    <!-- auto: the stream begins after the calibration (the controller awaits it there) -->
    <param name="wait_for_setpoint_streams" value="$(var n_sim_streams)"/>
    <param name="publish_robot_description" value="$(eval '\'$(var robot_state_publisher)\' not in [\'true\', \'True\', \'TRUE\', \'1\']')"/>
  </node>
  <!-- the same two nodes in one process: each parameter prefixed with its node (arm_composed.py);
       the controller's clock follows arm_sim's timing -->
  <node pkg="mr_actuator_ros" exec="arm_composed" output="screen" if="$(var composed)">
    <param from="$(var params_file)"/>
    <param name="torque_controller.mode" value="$(var controller)"/>
    <param name="torque_controller.calibration_file" value="$(var calibration_file)"/>
    <param name="torque_controller.calibrate_at_start" value="$(var cal_auto)"/>
    <param name="torque_controller.outputs" value="$(var plant_mode)"/>
    <param name="torque_controller.await_setpoint_streams" value="$(var n_ref)"/>
    <param name="arm_sim.timing" value="$(var timing)"/>
    <param name="arm_sim.mode" value="$(var plant_mode)"/>
    <param name="arm_sim.wait_for_subscribers" value="$(eval '1 + $(var n_rec)')"/>
    <param name="arm_sim.wait_for_recorders" value="$(var n_rec)"/>
    <param name="arm_sim.wait_for_clock_subscribers" value="$(eval '1 + $(var n_rec) + $(var n_ref)')"/>
    <param name="arm_sim.wait_for_setpoint_streams" value="$(var n_sim_streams)"/>
    <param name="arm_sim.publish_robot_description" value="$(eval '\'$(var robot_state_publisher)\' not in [\'true\', \'True\', \'TRUE\', \'1\']')"/>
  </node>
  <node pkg="robot_state_publisher" exec="robot_state_publisher" name="robot_state_publisher" output="screen" if="$(var robot_state_publisher)">
    <param name="robot_description" type="str" value="$(command 'cat $(find-pkg-share mr_actuator_ros)/urdf/mr_arm.urdf')"/>
    <param name="use_sim_time" value="$(var use_sim_time)"/>
  </node>
</launch>
