"""Start the observation-only air hockey agent on the simulated cell: ``ros2 launch lfo_bringup hockey_agent.launch.py``.

The nodes come from ``config/cells/hockey_agent.yaml``, the same description ``cell hockey_agent`` starts.
Build the primitive database first (``recognize_demonstrations --task hockey``); the selector reads
``var/hockey/observed.db`` relative to where you launch, or pass your own in the description.
"""

from lfo_bringup.launch_description import cell_launch_description


def generate_launch_description():
    return cell_launch_description('hockey_agent')
