# Settings the maze cell's nodes must agree on.
/**:
  ros__parameters:
    knob_ratio: 0.1            # board tilt per knob angle (driver teleop, demonstrator's hands)
