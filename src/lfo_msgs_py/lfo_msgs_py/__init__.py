"""The message layer of the learning-from-observation graph.

``topics`` names every topic with its standard type and QoS, ``frames`` the coordinate frames and
joints, ``values`` the typed values nodes exchange, ``codecs`` and ``envelope`` their wire forms.
These never import rclpy, so cores, the experiment harness and bag tools use them without ROS.
``lfo_msgs_py.ros`` is the rclpy half every node shares: QoS profiles, parameter declaration,
diagnostics and the node main loop.
"""
