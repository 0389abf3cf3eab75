# blob_tracker for the maze: the marble on the board, calibrated by the four corner markers.
# markers must be the layout's markers (config/maze/layouts/serpentine.yaml); a test checks it.
blob_tracker:
  ros__parameters:
    frame_id: board
    markers: [-0.135, 0.1125, 0.135, 0.1125, 0.135, -0.1125, -0.135, -0.1125]
    marker_hsv_low: [100, 120, 100]
    marker_hsv_high: [130, 255, 255]
    marker_radius_m: 0.004       # the markers are discs (the simulator draws them this size): a partly covered one is left out
    # marker_heights_m: [0.01, 0.01, 0.01, 0.01]   # markers raised on the board's frame (m), one per marker; absent: all on the surface
    objects: [marble]
    marble:
      hsv_low: [175, 110, 140]   # red wraps: hue 175-180 and 0-8 (the brown walls sit at 10-15)
      hsv_high: [8, 255, 255]
      radius_m: 0.0064
      min_area_px: 150.0
      max_area_px: 800.0
    calibration_period_s: 0.05
    lost_after_s: 0.1
    publish_debug_image: false
