# A second maze on the same board (0.276 x 0.231 m, the same frame and calibration markers): four lanes
# about 5 cm wide between 5 mm inner walls, joined by gaps at alternate ends, fourteen holes in the lanes'
# middles, so a marble keeps to a wall or falls. The lowest inner wall has an opening in its middle with a
# hole just past it: the short way drops through the opening past that hole to the goal at the bottom
# lane's left end; the long way goes on along the walls, down the right wall into the bottom-right corner
# and back along the bottom wall (about 0.2 m more). The reference path is the long way's.
# Schema: lfo_primitives_ros/maze/layout.py. Metres, board frame (x right, y away from the player).
schema: lfo_maze_layout
version: 1
name: narrow
board: {width: 0.276, height: 0.231}
marble_radius: 0.0064
walls:
  - [-0.138, 0.1095, 0.138, 0.1155]     # outer frame: top
  - [-0.138, -0.1155, 0.138, -0.1095]   # bottom
  - [-0.138, -0.1155, -0.132, 0.1155]   # left
  - [0.132, -0.1155, 0.138, 0.1155]     # right
  - [-0.132, 0.0535, 0.070, 0.0585]     # first inner wall, gap at the right
  - [-0.070, -0.0025, 0.132, 0.0025]    # second, gap at the left
  - [-0.132, -0.0585, -0.020, -0.0535]  # third, gap at the right and an opening in its middle
  - [0.030, -0.0585, 0.070, -0.0535]
holes:
  - [-0.070, 0.081, 0.0075]             # top lane
  - [0.000, 0.079, 0.0075]
  - [0.065, 0.081, 0.0075]
  - [0.060, 0.031, 0.0075]              # second lane
  - [0.000, 0.033, 0.0075]
  - [-0.055, 0.031, 0.0075]
  - [-0.112, 0.030, 0.0075]             # beside the way down the left gap
  - [0.060, -0.031, 0.0075]             # third lane, right of the opening
  - [0.100, -0.033, 0.0075]
  - [-0.060, -0.037, 0.0075]            # third lane, left of the opening
  - [0.024, -0.077, 0.0075]             # just past the opening
  - [0.085, -0.080, 0.0075]             # bottom lane
  - [-0.045, -0.080, 0.0075]
  - [-0.080, -0.072, 0.0075]
markers: [[-0.135, 0.1125], [0.135, 0.1125], [0.135, -0.1125], [-0.135, -0.1125]]
start: [-0.1254, 0.1029]
goal: [-0.108, -0.084, 0.010]
path:                                   # along the lanes' middles: a marble on a wall is nearer its own lane's
  - [-0.1254, 0.1029]                   # line than the next lane's, across 5 mm of wall
  - [0.1010, 0.0840]
  - [0.1010, 0.0280]
  - [-0.1010, 0.0280]
  - [-0.1010, -0.0280]
  - [0.1010, -0.0280]
  - [0.1010, -0.0840]
  - [-0.1080, -0.0840]
# The person's three games: quick the short way, steady and careful the long way.
demonstrations:
  - name: quick
    route: short way through the opening past the hole
    style: {speed: 0.045, corner_approach_speed: 0.025, speed_spread: 0.03}
    steps:
      - &leave_start {kind: leave_corner, to: [-0.1094, 0.1029], press: [0.0, 0.08]}
      - &top_wall {kind: roll_to_corner, to: [0.1256, 0.1031], press: [0.0, 0.08]}
      - &leave_top {kind: leave_corner, to: [0.1256, 0.0869], press: [0.08, 0.0]}
      - &right_wall {kind: roll_to_corner, to: [0.1256, 0.0089], press: [0.08, 0.0]}
      - &leave_right {kind: leave_corner, to: [0.1094, 0.0089], press: [0.0, -0.08]}
      - &off_wall {kind: roll_off_wall, to: [-0.089, 0.006], press: [0.0, -0.08]}
      - &down_gap {kind: guide, to: [-0.100, -0.018]}
      - {kind: guide, to: [0.003, -0.017]}
      - {kind: guide, to: [0.003, -0.108]}                      # down onto the bottom wall
      - &bottom_wall {kind: roll_from_wall, to: [-0.066, -0.1029], press: [0.0, -0.08]}
      - &let_go {kind: roll_from_wall, to: [-0.082, -0.091]}   # off the wall, well before the goal
      - &into_goal {kind: guide, to: [-0.108, -0.084]}
  - name: steady
    route: long way along the walls
    style: {speed: 0.039, speed_spread: 0.03}
    steps: &walls
      - *leave_start
      - *top_wall
      - *leave_top
      - *right_wall
      - *leave_right
      - *off_wall
      - *down_gap
      - {kind: guide, to: [-0.055, -0.0089]}
      - {kind: roll_to_corner, to: [0.1262, -0.0089], press: [0.0, 0.08]}   # right into it (it stopped short)
      - {kind: leave_corner, to: [0.1256, -0.0251], press: [0.08, 0.0]}
      - {kind: roll_to_corner, to: [0.1256, -0.1031], press: [0.08, 0.0]}
      - {kind: leave_corner, to: [0.1094, -0.1029], press: [0.0, -0.08]}
      - *bottom_wall
      - *let_go
      - *into_goal
  - name: careful
    route: long way along the walls
    style: {speed: 0.035, corner_approach_speed: 0.012, slow_radius: 0.04, speed_spread: 0.03}
    steps: *walls
