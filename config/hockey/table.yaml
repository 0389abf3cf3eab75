# The shipped air hockey table: the Robot Air Hockey Challenge's measured one (surface 1.948 x 1.038 m,
# goal 0.25 m wide, puck radius 0.03165 m, mallet radius 0.04815 m), with the puck's identified speed
# decay and the rims' and mallets' restitution. Schema: lfo_sim_bridge/hockey/table.py. SI units, frame
# `table` (origin at the surface centre, x towards the person's end, y to the robot's left, z up).
schema: lfo_hockey_table
version: 1
name: robot_air_hockey_challenge
surface: {length: 1.948, width: 1.038}
goal_width: 0.25
rim:
  thickness: 0.05           # m; thicker than a 10 m/s puck travels into it during a soft contact
  height: 0.02              # m above the surface
  restitution: 0.8          # normal speed out / in
  tangential_retention: 0.84  # tangential speed out / in
puck:
  radius: 0.03165
  height: 0.01              # m; taller than the arm driver's 5 mm paddle height tolerance, so a paddle within it hits
  mass: 0.015               # kg
  decay_per_s: 0.27         # linear damping of the puck's speed on the air cushion: v(t) = v0 exp(-decay t)
mallet:
  radius: 0.04815
  height: 0.03
  mass: 0.1                 # kg, the person's mallet (the robot's paddle is the URDF's)
  restitution: 0.8          # normal speed out / in, relative to the mallet
noise:
  restitution_sd: 0.02      # relative jitter of each impact's normal restitution
  angle_sd_rad: 0.02        # jitter of each impact's outgoing direction
  acceleration_sd: 0.02     # m/s^2, random acceleration of the puck (uneven air flow), held for period_s
  period_s: 0.02
