"""Helpers shared by the tests: isolated ROS domains, real processes, a graph probe."""
