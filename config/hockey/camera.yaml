# The humanoid's head camera (frame head_camera_optical of config/hockey/humanoid.urdf), in the format of
# ROS's camera_calibration tools. hockey_sim renders with these intrinsics and publishes them as
# /camera/camera_info; replace them with the calibration of the real camera.
# A wide lens (fx 320 px: 90 x 74 degrees): from the head, 0.70 m above the table at its end, the whole
# table is in view at the head's nominal tilt (0.9 rad), and at least five of its six markers
# (config/hockey/vision.yaml) stay in view over the head's play range (pan +-0.6, tilt 0.5-1.2 rad:
# lfo_sim_bridge.hockey.vision_check; benchmarks/hockey_vision.py prints the counts).
image_width: 640
image_height: 480
camera_name: head_camera
camera_matrix: {rows: 3, cols: 3, data: [320.0, 0.0, 319.5, 0.0, 320.0, 239.5, 0.0, 0.0, 1.0]}
distortion_model: plumb_bob
distortion_coefficients: {rows: 1, cols: 5, data: [0.0, 0.0, 0.0, 0.0, 0.0]}
rectification_matrix: {rows: 3, cols: 3, data: [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]}
projection_matrix: {rows: 3, cols: 4, data: [320.0, 0.0, 319.5, 0.0, 0.0, 320.0, 239.5, 0.0, 0.0, 0.0, 1.0, 0.0]}
