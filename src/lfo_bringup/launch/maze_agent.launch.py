"""Start the observation-only maze agent on the simulated cell: ``ros2 launch lfo_bringup maze_agent.launch.py``.

The nodes come from ``config/cells/maze_agent.yaml``, the same description ``cell maze_agent`` starts.
Build the primitive database first (``recognize_demonstrations``); the selector reads
``var/maze/observed.db`` relative to where you launch, or pass your own in the description.
"""

from lfo_bringup.launch_description import cell_launch_description


def generate_launch_description():
    return cell_launch_description('maze_agent')
