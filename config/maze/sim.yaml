# The simulated maze: the scripted demonstrator on the knobs, real time (the layout: cell.yaml).
maze_sim:
  ros__parameters:
    seed: 0
    time_mode: real_time
    real_time_factor: 1.0
    link_path: /tmp/lfo_maze_board
    player: demonstrator
    games: 0
    start_delay_s: 3.0
    dynamics_noise: 0.0
    image_noise: 2.0
