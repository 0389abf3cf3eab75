# Settings the hockey cell's nodes must agree on: the table's measures as the robot's side needs them
# (the same values as config/hockey/table.yaml, which the simulator loads; hockey_sim is to check they agree).
/**:
  ros__parameters:
    table_length: 1.948        # the playing surface inside the rims (m)
    table_width: 1.038
    goal_width: 0.25
    puck_radius: 0.03165
    mallet_radius: 0.04815
