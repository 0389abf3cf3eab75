"""ROS adapters of the framework and the drivers: each module is one executable."""
