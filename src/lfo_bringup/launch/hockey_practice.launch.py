"""Start the air hockey agent learning from its own shots: ``ros2 launch lfo_bringup hockey_practice.launch.py``.

The nodes come from ``config/cells/hockey_practice.yaml``, the same description ``cell hockey_practice`` starts.
The selector, the controllers and the learner use ``var/hockey/practice.db`` relative to where you launch: copy
the observed database there first (``make hockey-practice`` does), so what was observed stays as it was.
"""

from lfo_bringup.launch_description import cell_launch_description


def generate_launch_description():
    return cell_launch_description('hockey_practice')
