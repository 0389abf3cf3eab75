"""Cell bring-up: descriptions, the ``cell`` process supervisor and the launch_ros builder."""
