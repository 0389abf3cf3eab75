"""Cell bring-up: descriptions, the ``cell`` process supervisor and the launch_ros builder.

A package of its own because a cell starts nodes of every other package: bring-up inside any of
them would make that package depend on the ones that import it. Nothing depends on this one; the
nodes find the config it installs through the ament index (:mod:`lfo_msgs_py.config`).
"""
