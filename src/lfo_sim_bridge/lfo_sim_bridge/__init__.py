"""Simulated cells that stand in for the hardware.

The bridge publishes what the real cell would (camera images, device data on emulated device links)
and owns simulated time, so the drivers' and nodes' real code paths run on a machine with no robot.
The cores here are plain Python and never import rclpy; ``lfo_sim_bridge.nodes`` adapts them to ROS.
"""
