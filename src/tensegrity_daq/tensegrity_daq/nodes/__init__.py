"""ROS 2 node adapters (the only modules that import rclpy)."""
