# The air hockey agent learning from its own shots on the simulated cell: the agent cell (hockey_agent.yaml)
# plus practice_learner, which recognises every impact of the robot's paddle and the puck's flight after it
# from what the cell sees, and adds them to the environment models' samples (marked practice, one transaction
# a shot). The controllers' learned models follow the database: learnt again in the background when its
# revision changes, and used from the next primitive on. It learns into var/hockey/practice.db, a copy of the
# observed database (`make hockey-practice` makes it), so what was observed stays as it was.
cell: hockey_practice
description: Simulated air hockey cell played by the agent learning from its own shots (practice_learner) against the scripted person.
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
    params_files: [hockey/cell.yaml, hockey/agent.yaml]   # task: hockey
    parameters: {database: var/hockey/practice.db}
    required: true
  - name: primitive_controllers       # one node per primitive (<kind>_controller), one process
    package: lfo_primitives_ros
    executable: primitive_controllers
    params_files: [hockey/cell.yaml, hockey/agent.yaml]
    parameters: {database: var/hockey/practice.db, models_reload_period_s: 0.25}   # the learned models follow it
    required: true
  - name: practice_learner            # killed, it is restarted and goes on; every shot stored before stays
    package: lfo_primitives_ros
    executable: practice_learner
    params_files: [hockey/cell.yaml, hockey/agent.yaml]
    parameters: {database: var/hockey/practice.db}
    respawn: true
    respawn_delay: 1.0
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
