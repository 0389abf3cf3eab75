"""The framework's ROS side: recognition, selection, controllers, learning, drivers, bags."""
