# Board variant: levelled by a level sensor whose zero is off by less than its resolution.
#
# Range chosen (before any game was played on it): |bias| <= 3.5 mrad (0.2 deg) per axis, the
# resolution/zero accuracy of a low-cost two-axis MEMS inclinometer (0.1-0.25 deg is typical); the
# simulated sensor's 0.2 mrad noise is its repeatability, not its zero. Value: 3 mrad about x and
# -2 mrad about y, inside that range. Effect: after levelling the board rests tilted by minus the bias,
# so with the knobs "level" a marble is pulled by (5/7) g sin(3.6 mrad) = 0.025 m/s^2 towards
# +x and +y, of the order of the rolling resistance (0.004 g = 0.039 m/s^2); the demonstrations never
# felt it, and the driver cannot know it.
# Use: maze_practice --variant config/maze/variants/level_offset.yaml, or
#      ros2 run lfo_sim_bridge maze_sim --ros-args --params-file config/maze/variants/level_offset.yaml
maze_sim:
  ros__parameters:
    variant:
      name: level_offset
      description: level sensor zero off by 3 and -2 mrad (within a 0.2 deg sensor's resolution)
      board:
        level_bias_rad: [0.003, -0.002]
