# The observation-only maze agent on the simulated cell: `make run` starts this after building the
# primitive database from the shipped demonstrations (bags/maze/). Every part is its own process:
# the simulated board, camera and motor board, the driver in agent mode, vision, the referee (the
# games, from vision), the selector, the controllers (one node per primitive, in one process), and
# the game report, which ends the run after 10 games.
cell: maze_agent
description: Simulated maze played by the observation-only agent (selector and five primitive controllers).
use_sim_time: true
nodes:
  - name: maze_sim
    package: lfo_sim_bridge
    executable: maze_sim
    params_files: [maze/cell.yaml, maze/sim.yaml]
    # /clock with each camera frame (9 nodes take it); the first game once the agent listens, however slow its start
    parameters:
      player: none
      games: 10
      clock_rate_hz: 60.0
      await_nodes: [maze_driver, blob_tracker, referee, primitive_selector, leave_corner_controller,
                    roll_to_corner_controller, roll_off_wall_controller, roll_from_wall_controller, guide_controller]
    required: true
    nice: -10   # every node of the cell: CPU-bound processes beside it cannot stall the camera-to-command path,
                # and a node left at 0 starts late beside the others (a referee that missed game 1's start)
  - name: maze_driver
    package: lfo_primitives_ros
    executable: maze_driver
    params_files: [maze/cell.yaml, maze/driver.yaml]
    parameters: {mode: agent, resume_mode_after_link_loss: true, link_timeout_s: 0.25}
    required: true
    nice: -10
  - name: blob_tracker
    package: lfo_vision
    executable: blob_tracker
    params_files: [maze/vision.yaml]
    respawn: true
    respawn_delay: 1.0
    nice: -10
  - name: referee                     # the games as the cell sees them (/maze/game_events), as on a real cell
    package: lfo_primitives_ros
    executable: referee
    params_files: [maze/cell.yaml]
    required: true
    nice: -10
  - name: primitive_selector
    package: lfo_primitives_ros
    executable: primitive_selector
    params_files: [maze/agent.yaml]
    required: true
    nice: -10
  - name: primitive_controllers       # one node per primitive (<kind>_controller), one process
    package: lfo_primitives_ros
    executable: primitive_controllers
    params_files: [maze/agent.yaml]
    required: true
    nice: -10
  - name: game_report
    package: lfo_primitives_ros
    executable: game_report
    parameters: {games: 10}
    required: true
    nice: -10
  - name: scene_markers               # the layout, the marble and the agent's intent for RViz / Foxglove
    package: lfo_primitives_ros
    executable: scene_markers
    params_files: [maze/agent.yaml]   # the controllers' layout
    respawn: true
    respawn_delay: 1.0
    nice: -10
