# The simulated marble maze cell, as far as it exists: the nodes `cell maze_sim` and
# `ros2 launch lfo_primitives_ros maze_sim.launch.py` start. Schema: lfo_primitives_ros/bringup/description.py.
cell: maze_sim
description: Simulated marble maze cell (simulation bridge standing in for the board, camera and motor board).
use_sim_time: true
nodes:
  - name: sim_clock
    package: lfo_sim_bridge
    executable: sim_clock
    params_files: [maze/sim_clock.yaml]
    required: true
