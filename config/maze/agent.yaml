# The maze agent: primitive selection and sub-goals (paper, section 3) and the action controllers.
# Distances weigh the state (Mx, My, dMx, dMy, Bx, By) in m, m, m/s, m/s, rad, rad: 1 cm of position
# counts as much as 2 cm/s of velocity or 0.01 rad of tilt; chosen by trial, as in the paper.
primitive_selector:
  ros__parameters:
    database: var/maze/observed.db
    weights: [1.0, 1.0, 0.25, 0.25, 1.0, 1.0]
    alpha: 10000.0
    n: 2
    vote: 1
    preempt_on_new_kind: false
    reload_period_s: 1.0
    time_limit_s:
      leave_corner: 3.0
      roll_to_corner: 15.0
      roll_off_wall: 12.0
      roll_from_wall: 6.0
      guide: 8.0
    # Learning from practice (framework/practice.py): off, the observation-only agent (nearest
    # neighbour). On: the lowest Q_i + distance_cost_s * d_i among the `candidates` nearest points
    # chooses; sub-goals weigh candidates by exp(-(Q_i - Q_min) / value_temperature_s).
    # distance_cost_s: 1 cm of position costs 10 s, more than the few seconds between one primitive's value and
    # the next one's along the way. At 300 s (3 s a centimetre) a point 1-2 cm further on won over the one the
    # marble was at, for being nearer the goal: the agent skipped ahead, leaving a corner in a lane's middle
    # beside a hole (narrow layout, 40 practice games on each of six board variants: 29 falls at 300 s,
    # 16 at 1000 s, both beside the hole test of maze/task.py BoardSight, without the steel marble).
    practice:
      enabled: false
      candidates: 8
      distance_cost_s: 1000.0
      value_temperature_s: 1.0
# How the learner updates the values (Q += learning_rate * share * (target - Q)) and marks its points;
# an execution within merge_distance of a point it was made from updates that point, adding none.
practice_learner:
  ros__parameters:
    database: var/maze/observed.db
    learning_rate: 0.5
    merge_distance: 0.01
    source: practice
# Every node given this file: the task they serve (lfo_primitives_ros/bindings/maze.py), and the
# controllers' settings (`primitive_controllers` runs one node per kind, named <kind>_controller).
/**:
  ros__parameters:
    task: maze
    layout: maze/layouts/serpentine.yaml   # as cell.yaml's; maze/narrow.yaml changes both
    max_tilt: 0.03
    velocity_gain: 3.0
    press: 0.08
