# The narrow layout (maze/layouts/narrow.yaml: 5 cm lanes between 5 mm walls) in any maze cell, given after
# each node's own files:
#   cell maze_sim --params-file maze/narrow.yaml      # the demonstrator plays it, its plans in turn
#   cell maze_agent --params-file maze/narrow.yaml    # the agent, on the database of its demonstrations:
#   ros2-run lfo_primitives_ros recognize_demonstrations bags/maze_narrow/demo_* --layout maze/layouts/narrow.yaml \
#       --database var/maze_narrow/observed.db --replace
# The wildcard reaches every node that plays on a layout (simulator, referee, controllers, scene); the
# selector is named because agent.yaml names it for its database.
/**:
  ros__parameters:
    layout: maze/layouts/narrow.yaml
primitive_selector:
  ros__parameters:
    database: var/maze_narrow/observed.db
