# The simulated air hockey cell, the scripted person against the baseline: the nodes `cell hockey_sim` and
# `ros2 launch lfo_bringup hockey_sim.launch.py` start. Schema: lfo_bringup/description.py.
cell: hockey_sim
description: Simulated air hockey cell (the simulator stands in for the table, the humanoid's servo computer, its head camera and the person).
use_sim_time: true
nodes:
  - name: hockey_sim
    package: lfo_sim_bridge
    executable: hockey_sim
    params_files: [hockey/cell.yaml, hockey/sim.yaml]
    required: true
  - name: arm_driver                  # enabled by hockey_sim's operator once it answers the joint controller
    package: lfo_primitives_ros
    executable: arm_driver
    params_files: [hockey/arm_driver.yaml]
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
  - name: hockey_baseline             # the robot's hand-written player, through arm_driver
    package: lfo_primitives_ros
    executable: hockey_baseline
    params_files: [hockey/cell.yaml]
    required: true
