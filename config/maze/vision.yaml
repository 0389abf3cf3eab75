# blob_tracker for the maze: the marble on the board, calibrated by the four corner markers, which are
# read from the layout file (its `markers`, where the simulator draws them too): no copy here to go stale.
# The colour ranges are for the light the reference colours were seen in: each image is corrected to
# that light first (lfo_vision/lighting.py), so they hold from half to one and a half times the
# brightness and under colour casts. vision_setup measures all three for a real cell; these are the
# simulated camera's (lighting.choose_reference_points on its image of the level board, nominal
# light), which a test checks against what it renders.
blob_tracker:
  ros__parameters:
    frame_id: board
    layout: maze/layouts/serpentine.yaml   # the maze's layout; the same file as the other nodes' `layout`
    marker_hsv_low: [100, 120, 100]
    marker_hsv_high: [130, 255, 255]
    marker_radius_m: 0.004       # the markers are discs (the simulator draws them this size): a partly covered one is left out
    # marker_heights_m: [0.01, 0.01, 0.01, 0.01]   # markers raised on the board's frame (m), one per marker; absent: all on the surface
    objects: [marble]
    marble:
      # red wraps: hue 172-180 and 0-8 (the brown walls sit at 10-15); the whole shaded ball, from its
      # side away from the light (value 77) to the rim of its highlight (saturation 90)
      hsv_low: [172, 80, 55]
      hsv_high: [8, 255, 255]
      radius_m: 0.0064
      min_area_px: 150.0
      max_area_px: 800.0
    # where the light is measured (board m) and the colour (b, g, r) each showed: board, walls, goal
    reference_points: [0.1072, 0.1067, -0.1353, -0.1054, 0.1086, -0.0829, 0.1019, -0.0723,
                       -0.1062, 0.1061, -0.0237, -0.0377, 0.1142, -0.0711, 0.1030, -0.0790,
                       0.0011, 0.0715, -0.1349, 0.0022, 0.1147, -0.0784, 0.1091, -0.0750,
                       0.1294, 0.0185, 0.0218, -0.1128, 0.1075, -0.0678, 0.1069, -0.0717,
                       0.0483, 0.0033, -0.0568, -0.1124, 0.1075, -0.0790, -0.0626, 0.0287,
                       -0.0446, 0.1127, 0.1047, -0.0751, -0.0913, -0.0518, 0.0467, 0.1125,
                       0.1108, -0.0695, 0.0437, -0.0567, -0.1350, 0.0581, 0.1130, -0.0750,
                       0.0730, 0.0578, 0.1351, 0.0667, 0.1114, -0.0801, -0.0068, 0.0157,
                       0.0694, -0.1126, 0.1041, -0.0695, 0.0942, -0.0185, -0.1354, -0.0429,
                       0.1008, -0.0756, -0.0175, -0.0854, 0.1349, -0.0331, 0.1052, -0.0818,
                       -0.0717, 0.0744, -0.0028, 0.1126, -0.0902, -0.0068, 0.0269, 0.0376,
                       0.0162, -0.0242, -0.0963, -0.1120, -0.1033, 0.0321, 0.1280, -0.1124]
    reference_bgr: [140.4, 185.4, 214.7, 45.1, 76.2, 115.5, 60.7, 160.8, 60.2, 60.4, 160.3, 59.8,
                    140.9, 185.0, 215.4, 46.0, 75.6, 115.2, 60.6, 160.1, 59.8, 60.7, 160.4, 60.9,
                    140.0, 185.2, 215.4, 45.2, 75.7, 115.4, 60.3, 161.2, 60.2, 60.6, 160.0, 60.5,
                    140.6, 186.1, 214.7, 45.4, 75.8, 116.4, 60.7, 160.8, 59.9, 60.2, 160.6, 60.2,
                    140.6, 185.5, 215.2, 45.6, 75.0, 115.4, 59.7, 160.1, 60.1, 140.5, 185.9, 215.3,
                    44.8, 75.4, 115.0, 61.6, 160.6, 60.7, 140.9, 185.3, 216.0, 44.9, 75.9, 116.8,
                    61.1, 160.5, 60.8, 141.0, 185.3, 215.2, 45.4, 75.3, 114.9, 60.6, 160.6, 60.3,
                    140.4, 185.5, 215.1, 45.2, 76.0, 115.8, 61.1, 160.5, 60.6, 140.4, 185.5, 215.5,
                    44.6, 75.4, 115.7, 60.4, 160.1, 60.6, 140.0, 185.2, 215.8, 45.7, 75.4, 115.8,
                    59.8, 160.4, 61.0, 140.8, 185.6, 216.4, 45.6, 76.2, 115.3, 59.4, 160.8, 60.7,
                    140.0, 184.9, 215.2, 45.0, 76.0, 116.3, 140.3, 185.8, 215.1, 45.2, 75.9, 114.9,
                    140.8, 185.1, 215.6, 45.6, 74.8, 115.3, 140.9, 185.9, 215.2, 44.8, 75.2, 116.1]
    calibration_period_s: 0.05
    lost_after_s: 0.1
    publish_debug_image: false
