# The maze agent learning from practice on the simulated cell: the agent cell (maze_agent.yaml) with
# the selector choosing by value and practice_learner writing what each primitive taught into the
# database the selector rereads. It learns into var/maze/practice.db, a copy of the observed
# database (`make practice` makes it), so the observation-only database stays as it was observed.
# The board has the harness's imperfection (dynamics_noise 1 m/s^2), so its games compare with
# `maze_practice --protocol 0 5 0` of the same seed.
cell: maze_practice
description: Simulated maze played by the agent learning from practice (selector by value, practice_learner).
use_sim_time: true
nodes:
  - name: maze_sim
    package: lfo_sim_bridge
    executable: maze_sim
    params_files: [maze/cell.yaml, maze/sim.yaml]
    parameters:
      player: none
      games: 5
      clock_rate_hz: 60.0
      dynamics_noise: 1.0
      await_nodes: [maze_driver, blob_tracker, referee, primitive_selector, leave_corner_controller, practice_learner,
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
    parameters: {database: var/maze/practice.db, practice.enabled: true, reload_period_s: 0.25}
    required: true
    nice: -10
  - name: primitive_controllers
    package: lfo_primitives_ros
    executable: primitive_controllers
    params_files: [maze/agent.yaml]
    required: true
    nice: -10
  - name: practice_learner          # killed, it is restarted and goes on from every committed lesson
    package: lfo_primitives_ros
    executable: practice_learner
    params_files: [maze/agent.yaml]
    parameters: {database: var/maze/practice.db}
    respawn: true
    respawn_delay: 1.0
    nice: -10
  - name: game_report
    package: lfo_primitives_ros
    executable: game_report
    parameters: {games: 5}
    required: true
    nice: -10
  - name: scene_markers               # the layout, the marble and the agent's intent for RViz / Foxglove
    package: lfo_primitives_ros
    executable: scene_markers
    params_files: [maze/agent.yaml]   # the controllers' layout
    respawn: true
    respawn_delay: 1.0
    nice: -10
