# Board variant: slower motors, and play in the gears.
#
# Ranges chosen (before any game was played on it):
# - motor time constant 20-100 ms: small geared DC motors carrying a board and its linkage (nominal
#   30 ms, the model the driver was tuned against assumes 40 ms); value 80 ms, a heavier board or a
#   motor of another batch.
# - backlash 1.7-8.7 mrad (0.1-0.5 deg) at the board: a hobby spur gearbox's output play plus the
#   knob linkage; value 4 mrad (0.23 deg). The encoders sit on the motors, so the tilt the driver
#   counts differs from the board's by up to 2 mrad, and a reversal moves the board only once the
#   play is taken up.
# The motors' deadband stays nominal (2 % of full effort): the driver raises small demands to the
# deadband its configuration states (driver.yaml motor_deadband, from the board's data sheet), so a
# board whose deadband exceeds it is a driver set up for another board: with 4 % the board levelled
# on 1 seed of 5 (the levelling loop stops just outside its tolerance), and no game starts.
# Use: maze_practice --variant config/maze/variants/actuator.yaml, or as maze_sim's --params-file.
maze_sim:
  ros__parameters:
    variant:
      name: actuator
      description: motors lag 80 ms (nominal 30), 4 mrad backlash
      board:
        time_constant_s: 0.08
        backlash_rad: 0.004
