"""The rclpy half of the message layer, shared by every node of the graph."""
