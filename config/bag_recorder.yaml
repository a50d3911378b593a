# bag_recorder's parameters: rosbag2-compatible MCAP bags of the package's topics. One declaration
# each (the format is in mr_actuator_ros/parameters.py); all start-up only.
# config/arm_params.yaml is the params file generated from this.
bag_recorder:
  output:
    type: string
    default: ''
    description: bag directory to create; '' = rosbag2_<date>-<time> in the working directory, as ros2 bag record
  topics:
    type: string_array
    default: [mr_arm, joint_states, diagnostics, robot_description]
    description: topic names or prefixes to record (a selects a/b), relative ones resolved in the node's namespace; topics that appear later are picked up by discovery
  scenario:
    type: string
    default: ''
    description: the scenario name of scenarios.yaml the run follows, written to the bag's custom_data; `mr_arm analyze` then takes its settle window
  compression:
    type: string
    default: none
    choices: [none, zstd]
    description: MCAP chunk compression
  max_bag_size_bytes:
    type: integer
    default: 0
    unit: B
    range: [0, null]
    description: split into a new file past this size; 0 = off
  max_bag_duration_s:
    type: double
    default: 0.0
    unit: s
    range: [0.0, null]
    description: split into a new file past this duration; 0 = off
  chunk_duration_s:
    type: double
    default: 1.0
    unit: s
    gt: 0.0
    range: [null, 10.0]
    description: a chunk is closed (and the file flushed) at least this often; a killed recorder loses at most this much
  discovery_period_s:
    type: double
    default: 0.5
    unit: s
    gt: 0.0
    range: [null, 60.0]
    description: period of topic discovery
  qos_depth:
    type: integer
    default: 10000
    range: [1, 100000]
    description: history depth of every subscription (10 s at 1 kHz; a lockstep run at 3x real time fills 1000 in 0.3 s, and a reader full before the recorder's first take loses the run's head unseen); allocated only as messages wait
  executor:
    type: string
    default: poll
    choices: [poll, single, events]
    description: poll takes every pending message of every topic each poll_period_s in one batch (the default, the cheapest measured); single / events are rclpy's executors
  poll_period_s:
    type: double
    default: 0.002
    unit: s
    gt: 0.0
    range: [null, 0.1]
    description: poll executor period
  custom_data:
    type: string_array
    default: []
    description: KEY=VALUE pairs written to the bag's metadata custom_data
  thread_priority:
    type: integer
    default: 0
    range: [0, 99]
    description: SCHED_FIFO priority of all the node's threads, 1..99; 0 = time-shared (the default)
  dds_thread_priority:
    type: integer
    default: 0
    range: [0, 99]
    description: SCHED_FIFO priority of the middleware's threads only, when above thread_priority; 0 = time-shared (the default)
