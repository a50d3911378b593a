"""What each node runs, as plain Python (no rclpy): the core objects on their timing."""

OK, WARN, ERROR = 0, 1, 2              # diagnostic_msgs/DiagnosticStatus levels
