# blob_tracker for the air hockey cell: puck and both paddles on the table, seen from the humanoid's
# head camera (config/hockey/camera.yaml) while the head pans and tilts, so the table's homography is
# recalibrated from its six markers in every image and never made from fewer than four.
# markers are the table's calibration markers (x, y in the table frame, m); the simulator draws them from
# this file, so they cannot disagree. They lie on the robot's half, where the camera looks from: at least
# five of them are in view over the whole range the head plays in (pan +-0.6, tilt 0.5-1.2 rad; spread
# over the table, only two were at some poses), and the robot's half, where the arm must hit the puck, is
# mapped best (the far half, extrapolated, is measured within its 8 mm too: benchmarks/hockey_vision.py). marker_pixels: where each appears from the head's nominal pose
# (pan 0, tilt 0.9 rad), to tell them apart at first sight. radius_m is the height of the blob's plane:
# what the camera sees of the puck and the paddles is their top face (config/hockey/table.yaml).
blob_tracker:
  ros__parameters:
    frame_id: table
    markers: [-0.40, 0.10, -0.40, -0.10, -0.60, 0.40, -0.60, -0.40, -0.05, 0.20, -0.05, -0.20]  # no three on a line
    marker_pixels: [284.7, 229.1, 354.3, 229.1, 158.4, 290.5, 480.6, 290.5, 263.2, 153.9, 375.8, 153.9]
    min_markers: 4
    marker_hsv_low: [100, 120, 100]
    marker_hsv_high: [130, 255, 255]
    marker_min_area_px: 6.0
    marker_max_area_px: 1200.0
    marker_max_aspect: 4.0
    marker_search_px: 24
    marker_radius_m: 0.025         # the markers are discs (the simulator draws them this size too)
    min_visible: 0.9
    objects: [puck, robot_paddle, person_paddle]
    puck:
      hsv_low: [20, 150, 150]      # yellow
      hsv_high: [35, 255, 255]
      radius_m: 0.01               # the puck's top face (table.yaml puck height)
      disc_radius_m: 0.03165       # and its radius (table.yaml puck_radius)
      min_area_px: 8.0
      max_area_px: 2500.0
      max_aspect: 4.0
    robot_paddle:
      hsv_low: [172, 150, 130]     # red wraps: hue 172-180 and 0-8
      hsv_high: [8, 255, 255]
      radius_m: 0.03               # the paddle's top face (table.yaml mallet height)
      disc_radius_m: 0.04815       # table.yaml mallet_radius
      min_area_px: 15.0
      max_area_px: 6000.0
      max_aspect: 4.0
    person_paddle:
      hsv_low: [50, 150, 120]      # green
      hsv_high: [70, 255, 255]
      radius_m: 0.03
      disc_radius_m: 0.04815
      min_area_px: 15.0
      max_area_px: 6000.0
      max_aspect: 4.0
    # where the light is measured (table m, between the markers) and the colour (b, g, r) each showed
    # from the nominal head pose: the surface and the markers (lfo_vision/lighting.py; vision_setup
    # measures them for a real cell). The colour ranges are for that light.
    reference_points: [-0.0508, 0.1542, -0.6012, -0.3981, -0.6012, 0.3609, -0.4032, -0.1073,
                       -0.6012, 0.1080, -0.0507, -0.2002, -0.3489, 0.3072, -0.3919, 0.0967,
                       -0.4031, -0.3278, -0.6012, 0.4006, -0.6012, -0.1872, -0.0508, 0.2002,
                       -0.5841, -0.0389, -0.5927, 0.3883, -0.1985, -0.0211, -0.3994, -0.0904,
                       -0.5424, 0.2452, -0.2771, -0.2376, -0.5545, -0.3020, -0.2683, 0.2015,
                       -0.4677, -0.2067, -0.4745, 0.3556, -0.4362, 0.2002, -0.4745, 0.0042,
                       -0.2272, 0.0945, -0.2548, -0.1275, -0.5236, -0.1170, -0.3488, 0.0015,
                       -0.5011, 0.1191, -0.0508, 0.0372, -0.0507, -0.0833, -0.5635, 0.0397,
                       -0.5984, 0.2897, -0.5983, 0.1803, -0.4539, 0.2835, -0.5299, -0.3757,
                       -0.3765, -0.1850, -0.4846, -0.2746, -0.6012, -0.1202, -0.3725, -0.2615,
                       -0.5236, 0.1829, -0.1587, -0.2385, -0.4812, -0.0637, -0.1538, 0.2392,
                       -0.6012, -0.3361, -0.3648, 0.1660, -0.2639, 0.2772, -0.6012, -0.2468]
    reference_bgr: [222.7, 223.0, 218.0, 200.1, 60.2, 29.6, 222.1, 221.7, 218.9, 200.5, 61.0, 29.8,
                    223.3, 222.7, 218.6, 200.2, 59.6, 29.8, 222.1, 222.9, 218.5, 200.5, 60.4, 31.0,
                    222.4, 222.5, 218.7, 200.5, 60.3, 30.2, 222.9, 222.2, 219.2, 200.6, 60.9, 31.0,
                    222.2, 222.0, 218.2, 200.6, 60.7, 31.1, 222.5, 222.8, 219.4, 200.5, 60.7, 31.4,
                    221.6, 222.4, 218.1, 222.5, 221.8, 217.8, 222.3, 222.0, 217.9, 222.3, 223.4, 218.6,
                    223.0, 223.2, 218.6, 223.1, 222.0, 218.2, 222.6, 222.9, 218.8, 222.1, 222.4, 219.1,
                    222.4, 222.4, 217.7, 223.3, 223.0, 218.5, 223.6, 223.2, 218.7, 222.0, 222.7, 218.4,
                    221.6, 222.7, 218.5, 222.4, 222.6, 218.3, 221.8, 222.7, 218.6, 222.1, 222.5, 218.1,
                    222.8, 222.9, 219.2, 223.3, 221.6, 219.1, 222.4, 223.0, 218.8, 223.0, 221.9, 218.4,
                    223.1, 222.2, 218.0, 222.9, 222.4, 219.3, 222.1, 222.8, 218.4, 222.2, 223.2, 219.1,
                    221.6, 222.1, 217.9, 222.4, 222.9, 218.3, 222.8, 223.1, 218.3, 222.7, 222.1, 218.4,
                    222.7, 223.2, 217.8, 222.5, 222.5, 217.8, 222.2, 222.2, 218.4, 221.8, 222.8, 218.9]
    calibration_period_s: 0.0
    lost_after_s: 0.05
    search_px: 30
    acceleration_noise: 30.0
    measurement_noise: 0.002
    publish_debug_image: false
