# The arm driver on the simulated joint controller (hockey_sim emulates it on this UDP port). On the real
# cell set address to the humanoid's servo computer and enable with
# `ros2 service call /arm_driver/enable std_srvs/srv/Trigger`.
arm_driver:
  ros__parameters:
    address: udp://127.0.0.1:7600
    urdf: hockey/humanoid.urdf
    table_length_m: 1.948
    table_width_m: 1.038
    paddle_radius_m: 0.04815
    rim_clearance_m: 0.005
    command_timeout_s: 0.1
    max_paddle_speed: 1.5
    max_paddle_acceleration: 8.0
    edge_braking: 3.0
    # At least four of the six table markers stay in the camera's view inside these (tilt positive looks down).
    head_pan_limits: [-0.6, 0.6]
    head_tilt_limits: [0.5, 1.2]
    gaze_object: puck
    gaze_home: [0.0, 0.9]                # where the whole table is in view (hockey_sim starts the head there)
    link_timeout_s: 0.05
    state_rate_hz: 100.0                 # /hockey/joint_states and /hockey/paddle_state (the control loop runs at 500 Hz)
    reconnect_period_s: 0.5
