"""ROS adapters of the vision package: each module is one executable."""
