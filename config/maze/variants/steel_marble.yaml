# Board variant: another marble, a 5/8 inch (15.9 mm) steel ball instead of the 12.8 mm glass marble.
#
# Ranges chosen (before any game was played on it):
# - diameter 12-16 mm: the glass marbles and steel balls sold for such mazes; value 15.9 mm (radius
#   7.9 mm, nominal 6.4 mm). Its centre runs 1.5 mm further from a wall it rolls along, so it
#   passes the holes beside the walls at another distance, and it meets corners and gaps later.
# - mass: 16 g against 2.9 g. On a rigid board a rolling solid sphere's acceleration, (5/7) g sin(tilt),
#   does not depend on its mass or size; mass enters through the surface: a heavier ball indents the
#   wood more, so rolling resistance 0.004-0.008 g; value 0.006. Steel on wood is as inelastic as glass
#   (restitution kept nominal).
# Use: maze_practice --variant config/maze/variants/steel_marble.yaml, or as maze_sim's --params-file
# (the images still draw the layout's marble size; the physics uses this one).
maze_sim:
  ros__parameters:
    variant:
      name: steel_marble
      description: a 15.9 mm steel ball (nominal 12.8 mm glass), rolling resistance 0.006 g
      marble:
        radius_m: 0.0079
        rolling_resistance: 0.006
        static_resistance: 0.009
