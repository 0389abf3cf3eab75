# The hockey agent: primitive selection and sub-goals (paper, section 3) and the action controllers.
# Distances weigh the state (Px, Py, dPx, dPy, Hx, Hy) in m, m, m/s, m/s, m, m on the robot's side:
# 1 cm of the puck's position counts as much as 3 cm/s of its velocity or 2 cm of the paddle's place
# (where the puck is and goes decides the primitive; the paddle only says how soon it can be there).
primitive_selector:
  ros__parameters:
    database: var/hockey/observed.db
    weights: [1.0, 1.0, 0.1, 0.1, 0.25, 0.25]
    alpha: 100.0
    n: 3
    vote: 1
    preempt_on_new_kind: false
    reload_period_s: 1.0
    # A shot is over within a second or two of its decision; a defence once the puck has come;
    # idle is decided again every second while the puck is on the person's half.
    time_limit_s:
      straight_shot: 2.0
      bank_shot: 2.0
      defend_goal: 1.5
      slow_puck: 2.0
      idle: 1.0
    practice:
      enabled: false
      candidates: 8
      distance_cost_s: 300.0
      value_temperature_s: 1.0
# Learning from the robot's own shots (cell hockey_practice): into a copy of the observed database, never into it.
practice_learner:
  ros__parameters:
    database: var/hockey/practice.db
    source: practice
# Every node given this file: the task they serve (lfo_primitives_ros/bindings/hockey.py), and the
# controllers' settings (`primitive_controllers` runs one node per kind, named <kind>_controller;
# lfo_primitives_ros/hockey/controllers.py says what each one means).
/**:
  ros__parameters:
    task: hockey
    table: hockey/table.yaml
    urdf: hockey/humanoid.urdf
    models: learned                 # the environment models learned from the database's samples ('exact': the simulator's)
    database: var/hockey/observed.db
    max_strike_speed: 1.1
    strike_acceleration: 2.5
    braking: 3.0
    travel_speed: 0.8
    horizon_s: 1.5
    max_shot_speed: 3.0
    guard_x: -0.85
