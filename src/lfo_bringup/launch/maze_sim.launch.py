"""Start the simulated marble maze cell: ``ros2 launch lfo_bringup maze_sim.launch.py``.

The nodes come from ``config/cells/maze_sim.yaml``, the same description ``cell maze_sim`` starts.
"""

from lfo_bringup.launch_description import cell_launch_description


def generate_launch_description():
    return cell_launch_description('maze_sim')
