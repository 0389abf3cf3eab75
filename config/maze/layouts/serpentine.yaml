# The shipped maze: a BRIO-sized board (0.276 x 0.231 m) with three lanes joined by gaps at alternate
# ends and twelve holes placed so that a skilled player keeps to the walls and corners: the marble
# leaves the start corner, rolls along the top wall into the top-right corner, down the right wall into
# the corner on the middle wall, along the middle wall and off its end, is guided down to the bottom
# wall, rolls from it around a hole that sits against the wall, and is guided into the goal.
# Schema: lfo_primitives_ros/maze/layout.py. Metres, board frame (x right, y away from the player).
schema: lfo_maze_layout
version: 1
name: serpentine
board: {width: 0.276, height: 0.231}
marble_radius: 0.0064
walls:
  - [-0.138, 0.1095, 0.138, 0.1155]     # outer frame: top
  - [-0.138, -0.1155, 0.138, -0.1095]   # bottom
  - [-0.138, -0.1155, -0.132, 0.1155]   # left
  - [0.132, -0.1155, 0.138, 0.1155]     # right
  - [-0.132, 0.035, 0.070, 0.040]       # upper inner wall, gap at the right
  - [-0.070, -0.040, 0.132, -0.035]     # lower inner wall, gap at the left
holes:
  - [-0.085, 0.068, 0.0075]             # top lane, away from the top wall
  - [-0.030, 0.072, 0.0075]
  - [0.025, 0.068, 0.0075]
  - [0.098, 0.062, 0.0075]              # beside the way down the right wall
  - [0.080, 0.012, 0.0075]              # middle lane
  - [0.020, 0.002, 0.0075]
  - [-0.035, 0.012, 0.0075]
  - [-0.110, 0.018, 0.0075]
  - [-0.112, -0.075, 0.0075]            # bottom lane: below the left gap
  - [0.020, -0.100, 0.0075]             # against the bottom wall
  - [0.055, -0.050, 0.0075]             # under the lower inner wall
  - [0.080, -0.100, 0.0075]
markers: [[-0.135, 0.1125], [0.135, 0.1125], [0.135, -0.1125], [-0.135, -0.1125]]
start: [-0.1254, 0.1029]
goal: [0.108, -0.075, 0.010]
path:
  - [-0.1254, 0.1029]
  - [0.1254, 0.1029]
  - [0.1254, -0.0284]
  - [-0.0700, -0.0284]
  - [-0.0850, -0.0450]
  - [-0.0600, -0.0980]
  - [-0.0250, -0.1029]
  - [0.0100, -0.0750]
  - [0.1080, -0.0750]
# The person's three games (as the paper's differed: 23.3, 30.3 and 32.7 s). Two ways lead from the
# top-right corner to the goal: the long way along the walls (down the right wall into the corner on
# the lower inner wall, along it and off its end, down to the bottom wall and around the hole against
# it), and the short way past the holes (released from the right wall, guided across the middle lane
# below its holes, down through the left gap and straight to the goal past the hole under the lower
# inner wall): no corner to stop in, fewer walls to lean on.
demonstrations:
  - name: quick
    route: short way past the holes
    style: {speed: 0.042, corner_approach_speed: 0.025, speed_spread: 0.03}
    steps:
      - {kind: leave_corner, to: [-0.1094, 0.1029], press: [0.0, 0.08]}
      - {kind: roll_to_corner, to: [0.1256, 0.1031], press: [0.0, 0.08]}
      - {kind: leave_corner, to: [0.1256, 0.0869], press: [0.08, 0.0]}
      - {kind: roll_from_wall, to: [0.1256, -0.004], press: [0.08, 0.0]}
      - {kind: roll_from_wall, to: [0.118, -0.010]}           # letting go of the wall: off it, then guiding
      - {kind: guide, to: [-0.095, -0.022]}
      - {kind: guide, to: [-0.084, -0.060]}
      - {kind: guide, to: [0.108, -0.075]}
  - name: steady
    route: long way along the walls
    style: {speed: 0.034, speed_spread: 0.03}
    steps: &walls
      - {kind: leave_corner, to: [-0.1094, 0.1029], press: [0.0, 0.08]}
      - {kind: roll_to_corner, to: [0.1256, 0.1031], press: [0.0, 0.08]}
      - {kind: leave_corner, to: [0.1256, 0.0869], press: [0.08, 0.0]}
      - {kind: roll_to_corner, to: [0.1256, -0.0286], press: [0.08, 0.0]}
      - {kind: leave_corner, to: [0.1094, -0.0284], press: [0.0, -0.08]}
      - {kind: roll_off_wall, to: [-0.089, -0.032], press: [0.0, -0.08]}
      - {kind: guide, to: [-0.080, -0.062]}
      - {kind: guide, to: [-0.050, -0.108]}
      - {kind: roll_from_wall, to: [-0.025, -0.1029], press: [0.0, -0.10]}
      - {kind: roll_from_wall, to: [-0.016, -0.093]}
      - {kind: guide, to: [0.008, -0.076]}
      - {kind: guide, to: [0.108, -0.075]}
  - name: careful
    route: long way along the walls
    style: {speed: 0.031, corner_approach_speed: 0.012, slow_radius: 0.04, speed_spread: 0.03}
    steps: *walls
