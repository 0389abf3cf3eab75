# Board variant: the camera's calibration is a little off, so the state the agent decides from is.
#
# Ranges chosen (before any game was played on it):
# - shift 0-3 mm: markers placed by hand within 1 mm, and the marble's centre rides 6.4 mm above the
#   marker plane, which a camera 10 deg off square sees shifted by r tan(10 deg) = 1.1 mm; value
#   (2, -1.5) mm.
# - scale 0-1.5 %: the same height seen from a camera 0.6 m above the board, r / h = 1.1 %; value 1 %.
# - rotation 0-5 mrad: a 1 mm marker error across the 0.27 m board; value 4 mrad.
# In maze_practice the agent decides from the marble's state so transformed; under maze_sim the camera
# draws the marble there (the markers stay true), so the tracker reports it off by the same amount.
# Use: maze_practice --variant config/maze/variants/camera_error.yaml, or as maze_sim's --params-file.
maze_sim:
  ros__parameters:
    variant:
      name: camera_error
      description: vision off by (2, -1.5) mm, 1 % scale and 4 mrad rotation
      camera:
        offset_m: [0.002, -0.0015]
        scale_error: 0.01
        rotation_rad: 0.004
