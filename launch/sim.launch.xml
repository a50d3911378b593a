<!-- arm_sim alone: the simulated arm's hardware topics, for a user who brings their own controller.
       ros2 launch mr_actuator_ros sim.launch.xml timing:=realtime -->
<launch>
  <arg name="timing" default="realtime" description="realtime: wall clocks, as hardware; lockstep: arm_sim owns /clock and waits for every step's commands"/>
  <arg name="plant_mode" default="blocked" description="blocked (outputs on load cells) or free (the arm moves)"/>
  <arg name="params_file" default="$(find-pkg-share mr_actuator_ros)/config/arm_params.yaml" description="ROS 2 params file (the shipped defaults: config/arm_params.yaml)"/>
  <set_env name="FASTRTPS_DEFAULT_PROFILES_FILE" value="$(env FASTRTPS_DEFAULT_PROFILES_FILE '$(find-pkg-share mr_actuator_ros)/config/fastdds_profiles.xml')"/>
  <node pkg="mr_actuator_ros" exec="arm_sim" name="arm_sim" output="screen">
    <param from="$(var params_file)"/>
    <param name="timing" value="$(var timing)"/>
    <param name="mode" value="$(var plant_mode)"/>
  </node>
</launch>
