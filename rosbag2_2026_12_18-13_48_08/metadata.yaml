rosbag2_bagfile_information:
  version: 9
  storage_identifier: mcap
  duration:
    nanoseconds: 0
  starting_time:
    nanoseconds_since_epoch: 0
  message_count: 79
  topics_with_message_count:
  - topic_metadata:
      name: /diagnostics
      type: diagnostic_msgs/msg/DiagnosticArray
      serialization_format: cdr
      offered_qos_profiles:
      - history: unknown
        depth: 0
        reliability: reliable
        durability: volatile
        deadline:
          sec: 9223372036
          nsec: 854775807
        lifespan:
          sec: 9223372036
          nsec: 854775807
        liveliness: automatic
        liveliness_lease_duration:
          sec: 9223372036
          nsec: 854775807
        avoid_ros_namespace_conventions: false
      type_description_hash: RIHS01_5a8a36efb05fb25070fa0fb3810290c0e6cd4862b54a8fb975a1ee8dc55a333e
    message_count: 38
  - topic_metadata:
      name: /mr_arm/torque_setpoint
      type: sensor_msgs/msg/JointState
      serialization_format: cdr
      offered_qos_profiles:
      - history: unknown
        depth: 0
        reliability: reliable
        durability: transient_local
        deadline:
          sec: 9223372036
          nsec: 854775807
        lifespan:
          sec: 9223372036
          nsec: 854775807
        liveliness: automatic
        liveliness_lease_duration:
          sec: 9223372036
          nsec: 854775807
        avoid_ros_namespace_conventions: false
      type_description_hash: RIHS01_a13ee3a330e346c9d87b5aa18d24e11690752bd33a0350f11c5882bc9179260e
    message_count: 41
  - topic_metadata:
      name: /joint_states
      type: sensor_msgs/msg/JointState
      serialization_format: cdr
      offered_qos_profiles:
      - history: unknown
        depth: 0
        reliability: reliable
        durability: volatile
        deadline:
          sec: 9223372036
          nsec: 854775807
        lifespan:
          sec: 9223372036
          nsec: 854775807
        liveliness: automatic
        liveliness_lease_duration:
          sec: 9223372036
          nsec: 854775807
        avoid_ros_namespace_conventions: false
      type_description_hash: RIHS01_a13ee3a330e346c9d87b5aa18d24e11690752bd33a0350f11c5882bc9179260e
    message_count: 0
  - topic_metadata:
      name: /mr_arm/clutch/joint1_neg/current_command
      type: std_msgs/msg/Float64
      serialization_format: cdr
      offered_qos_profiles: []
      type_description_hash: RIHS01_705ba9c3d1a09df43737eb67095534de36fd426c0587779bda2bc51fe790182a
    message_count: 0
  - topic_metadata:
      name: /mr_arm/clutch/joint1_pos/current_command
      type: std_msgs/msg/Float64
      serialization_format: cdr
      offered_qos_profiles: []
      type_description_hash: RIHS01_705ba9c3d1a09df43737eb67095534de36fd426c0587779bda2bc51fe790182a
    message_count: 0
  - topic_metadata:
      name: /mr_arm/clutch/joint2/current_command
      type: std_msgs/msg/Float64
      serialization_format: cdr
      offered_qos_profiles: []
      type_description_hash: RIHS01_705ba9c3d1a09df43737eb67095534de36fd426c0587779bda2bc51fe790182a
    message_count: 0
  - topic_metadata:
      name: /mr_arm/controller_state
      type: sensor_msgs/msg/JointState
      serialization_format: cdr
      offered_qos_profiles:
      - history: unknown
        depth: 0
        reliability: reliable
        durability: volatile
        deadline:
          sec: 9223372036
          nsec: 854775807
        lifespan:
          sec: 9223372036
          nsec: 854775807
        liveliness: automatic
        liveliness_lease_duration:
          sec: 9223372036
          nsec: 854775807
        avoid_ros_namespace_conventions: false
      type_description_hash: RIHS01_a13ee3a330e346c9d87b5aa18d24e11690752bd33a0350f11c5882bc9179260e
    message_count: 0
  - topic_metadata:
      name: /mr_arm/current_command
      type: sensor_msgs/msg/JointState
      serialization_format: cdr
      offered_qos_profiles:
      - history: unknown
        depth: 0
        reliability: reliable
        durability: volatile
        deadline:
          sec: 9223372036
          nsec: 854775807
        lifespan:
          sec: 9223372036
          nsec: 854775807
        liveliness: automatic
        liveliness_lease_duration:
          sec: 9223372036
          nsec: 854775807
        avoid_ros_namespace_conventions: false
      type_description_hash: RIHS01_a13ee3a330e346c9d87b5aa18d24e11690752bd33a0350f11c5882bc9179260e
    message_count: 0
  - topic_metadata:
      name: /mr_arm/ground_truth/effort
      type: sensor_msgs/msg/JointState
      serialization_format: cdr
      offered_qos_profiles:
      - history: unknown
        depth: 0
        reliability: reliable
        durability: volatile
        deadline:
          sec: 9223372036
          nsec: 854775807
        lifespan:
          sec: 9223372036
          nsec: 854775807
        liveliness: automatic
        liveliness_lease_duration:
          sec: 9223372036
          nsec: 854775807
        avoid_ros_namespace_conventions: false
      type_description_hash: RIHS01_a13ee3a330e346c9d87b5aa18d24e11690752bd33a0350f11c5882bc9179260e
    message_count: 0
  - topic_metadata:
      name: /mr_arm/joint1/torque_setpoint
      type: std_msgs/msg/Float64
      serialization_format: cdr
      offered_qos_profiles: []
      type_description_hash: RIHS01_705ba9c3d1a09df43737eb67095534de36fd426c0587779bda2bc51fe790182a
    message_count: 0
  - topic_metadata:
      name: /mr_arm/joint2/torque_setpoint
      type: std_msgs/msg/Float64
      serialization_format: cdr
      offered_qos_profiles: []
      type_description_hash: RIHS01_705ba9c3d1a09df43737eb67095534de36fd426c0587779bda2bc51fe790182a
    message_count: 0
  - topic_metadata:
      name: /mr_arm/sensors
      type: sensor_msgs/msg/JointState
      serialization_format: cdr
      offered_qos_profiles:
      - history: unknown
        depth: 0
        reliability: reliable
        durability: volatile
        deadline:
          sec: 9223372036
          nsec: 854775807
        lifespan:
          sec: 9223372036
          nsec: 854775807
        liveliness: automatic
        liveliness_lease_duration:
          sec: 9223372036
          nsec: 854775807
        avoid_ros_namespace_conventions: false
      type_description_hash: RIHS01_a13ee3a330e346c9d87b5aa18d24e11690752bd33a0350f11c5882bc9179260e
    message_count: 0
  compression_format: ''
  compression_mode: ''
  relative_file_paths:
  - rosbag2_2026_12_18-13_48_08_0.mcap
  files:
  - path: rosbag2_2026_12_18-13_48_08_0.mcap
    starting_time:
      nanoseconds_since_epoch: 0
    duration:
      nanoseconds: 0
    message_count: 79
  custom_data:
    recorder: mr_actuator_ros bag_recorder
    topics_selected: /mr_arm,/joint_states,/diagnostics
    recorder_received: '{"/diagnostics": 38, "/joint_states": 0, "/mr_arm/clutch/joint1_neg/current_command":
      0, "/mr_arm/clutch/joint1_pos/current_command": 0, "/mr_arm/clutch/joint2/current_command":
      0, "/mr_arm/controller_state": 0, "/mr_arm/current_command": 0, "/mr_arm/ground_truth/effort":
      0, "/mr_arm/joint1/torque_setpoint": 0, "/mr_arm/joint2/torque_setpoint": 0,
      "/mr_arm/sensors": 0, "/mr_arm/torque_setpoint": 41}'
    recorder_dropped: '{"/diagnostics": 0, "/joint_states": 0, "/mr_arm/clutch/joint1_neg/current_command":
      0, "/mr_arm/clutch/joint1_pos/current_command": 0, "/mr_arm/clutch/joint2/current_command":
      0, "/mr_arm/controller_state": 0, "/mr_arm/current_command": 0, "/mr_arm/ground_truth/effort":
      0, "/mr_arm/joint1/torque_setpoint": 0, "/mr_arm/joint2/torque_setpoint": 0,
      "/mr_arm/sensors": 0, "/mr_arm/torque_setpoint": 0}'
    recorder_lost_upstream: '{"/diagnostics": 0, "/joint_states": 0, "/mr_arm/clutch/joint1_neg/current_command":
      0, "/mr_arm/clutch/joint1_pos/current_command": 0, "/mr_arm/clutch/joint2/current_command":
      0, "/mr_arm/controller_state": 0, "/mr_arm/current_command": 0, "/mr_arm/ground_truth/effort":
      0, "/mr_arm/joint1/torque_setpoint": 0, "/mr_arm/joint2/torque_setpoint": 0,
      "/mr_arm/sensors": 0, "/mr_arm/torque_setpoint": 0}'
  ros_distro: jazzy
