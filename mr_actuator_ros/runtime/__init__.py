"""What each node runs, as plain Python (no rclpy): the core objects on their timing."""
