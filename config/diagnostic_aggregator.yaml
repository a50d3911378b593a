# diagnostic_aggregator's analyzers for this package's /diagnostics (apt
# ros-jazzy-diagnostic-aggregator): one GenericAnalyzer per node, so that each status the nodes
# publish lands in exactly one group (test_experiment_ros.py checks it on a run's bag).
#   ros2 run diagnostic_aggregator aggregator_node --ros-args --params-file \
#       $(ros2 pkg prefix mr_actuator_ros)/share/mr_actuator_ros/config/diagnostic_aggregator.yaml
# Status names are "<node>: <item>" (nodes/common.py status()); a namespace does not change them.
analyzers:
  ros__parameters:
    path: MR arm
    simulated_hardware:
      type: diagnostic_aggregator/GenericAnalyzer
      path: Simulated hardware
      startswith: ['arm_sim: ']
      remove_prefix: ['arm_sim: ']
      expected: ['arm_sim: plant', 'arm_sim: clutch joint1_pos', 'arm_sim: clutch joint1_neg',
                 'arm_sim: clutch joint2']
    torque_loops:
      type: diagnostic_aggregator/GenericAnalyzer
      path: Torque loops
      startswith: ['torque_controller: ']
      remove_prefix: ['torque_controller: ']
      expected: ['torque_controller: loop joint1_pos', 'torque_controller: loop joint1_neg',
                 'torque_controller: loop joint2']
    references:
      type: diagnostic_aggregator/GenericAnalyzer
      path: Torque references
      startswith: ['torque_reference: ']
      remove_prefix: ['torque_reference: ']
    recorder:
      type: diagnostic_aggregator/GenericAnalyzer
      path: Bag recorder
      startswith: ['bag_recorder: ']
      remove_prefix: ['bag_recorder: ']
