# Settings the maze cell's nodes must agree on.
/**:
  ros__parameters:
    layout: maze/layouts/serpentine.yaml   # the maze played (simulator, referee); another: `cell ... --params-file maze/narrow.yaml`
    knob_ratio: 0.1            # board tilt per knob angle (driver teleop, demonstrator's hands)
    stuck_timeout_s: 10.0      # no progress this long is a stuck marble (referee, and the simulator's own judgement)
