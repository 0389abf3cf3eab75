"""Start the maze agent learning from practice on the simulated cell: ``ros2 launch lfo_bringup maze_practice.launch.py``.

The nodes come from ``config/cells/maze_practice.yaml``, the same description ``cell maze_practice`` starts.
The selector and the learner use ``var/maze/practice.db`` relative to where you launch: copy the
observed database there first (``make practice`` does), so what was observed stays as it was.
"""

from lfo_bringup.launch_description import cell_launch_description


def generate_launch_description():
    return cell_launch_description('maze_practice')
