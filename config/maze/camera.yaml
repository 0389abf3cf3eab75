# The maze cell's overhead camera, in the format of ROS's camera_calibration tools. The camera node
# publishes it as /camera/camera_info on the real cell; maze_sim renders with the same intrinsics.
# Replace it with the calibration of the real camera.
image_width: 640
image_height: 480
camera_name: maze_overhead
camera_matrix: {rows: 3, cols: 3, data: [800.0, 0.0, 319.5, 0.0, 800.0, 239.5, 0.0, 0.0, 1.0]}
distortion_model: plumb_bob
distortion_coefficients: {rows: 1, cols: 5, data: [0.0, 0.0, 0.0, 0.0, 0.0]}
rectification_matrix: {rows: 3, cols: 3, data: [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]}
projection_matrix: {rows: 3, cols: 4, data: [800.0, 0.0, 319.5, 0.0, 0.0, 800.0, 239.5, 0.0, 0.0, 0.0, 1.0, 0.0]}
