"""The framework's ROS side: recognition, selection, controllers, learning, drivers, bags, bring-up.

``lfo_primitives_ros.bringup`` holds the cell descriptions' loader, the ``cell`` process supervisor
and the builder that turns the same description into a ``launch_ros`` launch description.
"""
