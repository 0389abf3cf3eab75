# The observation-only air hockey agent against the scripted person on the simulated cell: `cell hockey_agent`
# (and `ros2 launch lfo_bringup hockey_agent.launch.py`) after building the primitive database from the shipped
# demonstrations (`recognize_demonstrations --task hockey bags/hockey/* --database var/hockey/observed.db`).
# Every part is its own process: the simulated table, servo computer, head camera and person; the arm driver;
# vision; the referee (the games, from the camera); the selector and the controllers (one node per primitive,
# in one process) bound to the hockey task; the scene for RViz; and the game report, which ends the run after
# 3 games (a game: 60 s from its first serve, the referee's game_s). Synchronous time, as scripts/hockey_play.py:
# the graph runs at about 0.3x real time here, and a run is its seed's however busy the machine, but for the
# frames between two primitives (no controller plans then): hockey_sim gives those up after sync_plan_wait_s.
cell: hockey_agent
description: Simulated air hockey cell played by the observation-only agent (selector and five primitive controllers) against the scripted person.
use_sim_time: true
nodes:
  - name: hockey_sim
    package: lfo_sim_bridge
    executable: hockey_sim
    params_files: [hockey/cell.yaml, hockey/sim.yaml]
    parameters: {time_mode: synchronous, sync_stall_s: 5.0, sync_plan_wait_s: 0.25, progress_period_s: 30.0}
    required: true
  - name: arm_driver                  # enabled by hockey_sim's operator once it answers the joint controller
    package: lfo_primitives_ros
    executable: arm_driver
    params_files: [hockey/arm_driver.yaml]
    parameters: {link_timeout_s: 10.0}   # synchronous time: a paused machine is no lost link
    required: true
  - name: blob_tracker                # the puck and both paddles from the head camera
    package: lfo_vision
    executable: blob_tracker
    params_files: [hockey/vision.yaml]
    parameters:
      publish_debug_image: true       # drawn only while someone subscribes: a synchronous hockey_sim, for every frame's answer
    respawn: true
    respawn_delay: 1.0
  - name: referee                     # the games as the cell sees them (/hockey/game_events), from the camera
    package: lfo_primitives_ros
    executable: referee
    params_files: [hockey/cell.yaml]
    parameters: {task: hockey}
    required: true
  - name: primitive_selector
    package: lfo_primitives_ros
    executable: primitive_selector
    params_files: [hockey/cell.yaml, hockey/agent.yaml]   # task: hockey, database: var/hockey/observed.db
    required: true
  - name: primitive_controllers       # one node per primitive (<kind>_controller), one process
    package: lfo_primitives_ros
    executable: primitive_controllers
    params_files: [hockey/cell.yaml, hockey/agent.yaml]
    required: true
  - name: game_report
    package: lfo_primitives_ros
    executable: game_report
    params_files: [hockey/cell.yaml]
    parameters: {task: hockey, games: 3}
    required: true
  - name: scene_markers               # the table, puck, paddles and the agent's intent for RViz / Foxglove
    package: lfo_primitives_ros
    executable: scene_markers
    params_files: [hockey/cell.yaml]
    parameters: {task: hockey}
    respawn: true
    respawn_delay: 1.0
