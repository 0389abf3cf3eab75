"""Start the simulated air hockey cell: ``ros2 launch lfo_bringup hockey_sim.launch.py``.

The nodes come from ``config/cells/hockey_sim.yaml``, the same description ``cell hockey_sim`` starts.
"""

from lfo_bringup.launch_description import cell_launch_description


def generate_launch_description():
    return cell_launch_description('hockey_sim')
