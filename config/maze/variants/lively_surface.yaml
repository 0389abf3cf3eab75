# Board variant: a smooth lacquered board with harder walls.
#
# Ranges chosen (before any game was played on it), as for sticky_surface.yaml:
# - rolling resistance 0.002-0.010 (times g); value 0.002, the smooth end (nominal 0.004); static
#   resistance 1.5 times it.
# - wall restitution 0.1-0.4; value 0.4, the hard end (nominal 0.3). Wall friction 0.05 (range 0.05-0.3).
# A marble that rolls further and bounces more than the one the person played.
# Use: maze_practice --variant config/maze/variants/lively_surface.yaml, or as maze_sim's --params-file.
maze_sim:
  ros__parameters:
    variant:
      name: lively_surface
      description: rolling resistance 0.002 g (nominal 0.004), wall restitution 0.4 (nominal 0.3)
      marble:
        rolling_resistance: 0.002
        static_resistance: 0.003
        restitution: 0.4
        wall_friction: 0.05
