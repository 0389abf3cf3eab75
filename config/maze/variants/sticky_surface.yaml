# Board variant: a rougher (dusty, unvarnished) board and deader walls.
#
# Ranges chosen (before any game was played on it):
# - rolling resistance 0.002-0.010 (times g) for a glass marble on wood, from varnished to raw or
#   dusty (nominal 0.004); value 0.008. Static resistance kept 1.5 times rolling, as nominal.
# - wall restitution 0.1-0.4, wooden walls being very inelastic (shared/design/system.md); value 0.15,
#   the soft end (nominal 0.3). Wall friction 0.1-0.3; value 0.2 (nominal 0.1).
# Use: maze_practice --variant config/maze/variants/sticky_surface.yaml, or as maze_sim's --params-file.
maze_sim:
  ros__parameters:
    variant:
      name: sticky_surface
      description: rolling resistance 0.008 g (nominal 0.004), wall restitution 0.15 (nominal 0.3)
      marble:
        rolling_resistance: 0.008
        static_resistance: 0.012
        restitution: 0.15
        wall_friction: 0.2
