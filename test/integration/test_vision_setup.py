"""vision_setup as a person runs it on a cell: frames from the live camera topics of maze_sim, a separate process."""

from __future__ import annotations

import math
import re
from pathlib import Path

import pytest

from lfo_primitives_ros.maze.layout import load_layout
from lfo_vision.config import load_tracker_params
from support.ros_graph import REPO_ROOT, ProcessRunner, executable

pytestmark = pytest.mark.integration
CONFIG = REPO_ROOT / 'config'
LAYOUT = load_layout(CONFIG / 'maze' / 'layouts' / 'serpentine.yaml')


def test_the_set_up_from_the_live_camera_finds_the_marble_where_the_simulator_put_it(processes: ProcessRunner,
                                                                                      tmp_path: Path) -> None:
    """The simulator's first game puts the marble on the start at once; nobody plays, so it stays there."""
    processes.start([executable('lfo_sim_bridge', 'maze_sim'), '--ros-args', '-p', f'link_path:={tmp_path / "board"}',
                     '-p', 'start_delay_s:=0.0', '-p', 'stuck_timeout_s:=600.0'], name='maze_sim')
    output = tmp_path / 'vision.yaml'
    code, printed = processes.run([executable('lfo_vision', 'vision_setup'), '--template', CONFIG / 'maze' / 'vision.yaml',
                                   '--output', output, '--frames', '5', '--timeout', '120'], name='vision_setup', timeout=180)
    assert code == 0, printed
    found = re.search(r'marble: at \((-?[\d.]+), (-?[\d.]+)\) m', printed)
    assert found, printed
    assert math.hypot(float(found[1]) - LAYOUT.start[0], float(found[2]) - LAYOUT.start[1]) < 0.001
    assert load_tracker_params(output).objects[0].name == 'marble'
    assert output.with_suffix('.png').is_file()


def test_without_a_camera_it_says_what_it_waited_for_and_exits_non_zero(processes: ProcessRunner, tmp_path: Path) -> None:
    code, printed = processes.run([executable('lfo_vision', 'vision_setup'), '--template', CONFIG / 'maze' / 'vision.yaml',
                                   '--output', tmp_path / 'vision.yaml', '--timeout', '2'], name='vision_setup')
    assert code == 2
    assert 'no /camera/camera_info within 2 s' in printed and 'is the camera running' in printed
    assert not (tmp_path / 'vision.yaml').exists()
