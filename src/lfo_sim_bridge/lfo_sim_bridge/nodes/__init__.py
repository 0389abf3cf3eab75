"""ROS adapters of the simulation bridge: each module is one executable."""
