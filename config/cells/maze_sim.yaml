# The simulated marble maze cell: the nodes `cell maze_sim` and
# `ros2 launch lfo_bringup maze_sim.launch.py` start. Schema: lfo_bringup/description.py.
cell: maze_sim
description: Simulated marble maze cell (the simulation bridge stands in for the board, camera and motor board).
use_sim_time: true
nodes:
  - name: maze_sim
    package: lfo_sim_bridge
    executable: maze_sim
    params_files: [maze/cell.yaml, maze/sim.yaml]
    # the first game once they are up: a referee that first receives the marble after it has left the start
    # judges no game (scripts/record_demonstrations.py, which adds its recorder: 8 of 14 takes lost without)
    parameters:
      await_nodes: [maze_driver, blob_tracker, referee]
    required: true
  - name: maze_driver
    package: lfo_primitives_ros
    executable: maze_driver
    params_files: [maze/cell.yaml, maze/driver.yaml]
    required: true
  - name: blob_tracker
    package: lfo_vision
    executable: blob_tracker
    params_files: [maze/vision.yaml]
    respawn: true
    respawn_delay: 1.0
  - name: scene_markers               # the layout, the marble and the agent's intent for RViz / Foxglove
    package: lfo_primitives_ros
    executable: scene_markers
    respawn: true
    respawn_delay: 1.0
  - name: referee                     # the games as the cell sees them (/maze/game_events), as on a real cell
    package: lfo_primitives_ros
    executable: referee
    params_files: [maze/cell.yaml]
    required: true
