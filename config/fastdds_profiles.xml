<?xml version="1.0" encoding="UTF-8" ?>
<!-- Fast DDS defaults for the package's processes (rmw_fastrtps_cpp reads this file through
     FASTRTPS_DEFAULT_PROFILES_FILE; mr_arm's process runner sets it unless the user has).
     ROS QoS (history, depth, reliability, durability) still comes from the nodes; only what
     ROS QoS does not set is here.
     heartbeatPeriod 50 ms (Fast DDS default: 3 s): a reliable reader that missed samples asks
     for them only after a writer's heartbeat. At 3 s, samples a recorder missed in a ~0.25 s
     reception stall (seen here when a participant joins) had left the publishers' 1000-sample
     (1 s) histories before it could ask: test_record_sigint_counts_and_decoding lost 32-190 of
     3000 in 1 run of 3-7. -->
<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <data_writer profile_name="mr_actuator_ros_writer" is_default_profile="true">
    <times>
      <heartbeatPeriod>
        <sec>0</sec>
        <nanosec>50000000</nanosec>
      </heartbeatPeriod>
    </times>
  </data_writer>
</profiles>
