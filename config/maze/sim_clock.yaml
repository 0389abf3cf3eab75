# Simulated time of the maze cell: one /clock step per 60 Hz camera frame.
sim_clock:
  ros__parameters:
    rate_hz: 60.0
    real_time_factor: 1.0
    progress_period_s: 5.0
