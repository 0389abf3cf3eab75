"""How drivers reach their hardware: device links (serial, UDP), the frames on them, and the loop that keeps one open.

Task-independent: the maze's motor board and the humanoid's joint controller are each a frame format
(:mod:`~lfo_primitives_ros.devices.framing`) over a link (:mod:`~lfo_primitives_ros.devices.link`).
Nothing here imports rclpy.
"""
