"""A clean clone builds with colcon as on a robot PC, and its cell is seen from another process.

This catches what a green run in a working tree hides: a file that was never committed, a data
file setup.py does not install, an executable that lands outside ``lib/<package>``.
"""

from __future__ import annotations

import os
import subprocess
from pathlib import Path

import pytest

from lfo_msgs_py.topics import CAMERA_IMAGE, CLOCK
from support.cells import maze_cell
from support.ros_graph import REPO_ROOT, GraphProbe, ProcessRunner

pytestmark = pytest.mark.integration

EXECUTABLES = {'lfo_sim_bridge': ['sim_clock', 'maze_sim', 'maze_experiment', 'maze_referee_agreement'],
               'lfo_bringup': ['cell'],
               'lfo_primitives_ros': ['maze_driver', 'recognize_demonstrations', 'primitive_recognizer',
                                      'primitive_selector', 'primitive_controller', 'primitive_controllers', 'referee',
                                      'game_report', 'scene_markers']}
PACKAGES = ['lfo_msgs_py', 'lfo_vision', 'lfo_primitives_ros', 'lfo_sim_bridge', 'lfo_bringup']


def _environment_without_this_workspace() -> dict[str, str]:
    env = {k: v for k, v in os.environ.items()
           if k not in {'AMENT_PREFIX_PATH', 'COLCON_PREFIX_PATH', 'PYTHONPATH', 'CMAKE_PREFIX_PATH',
                        'FASTRTPS_DEFAULT_PROFILES_FILE'}}
    env['PATH'] = os.pathsep.join(p for p in env['PATH'].split(os.pathsep) if not p.startswith(str(REPO_ROOT / 'scripts')))
    return env


def test_a_clean_clone_builds_and_its_cell_publishes(processes: ProcessRunner, probe: GraphProbe, tmp_path: Path) -> None:
    clone = tmp_path / 'clone'
    subprocess.run(['git', 'clone', '--quiet', str(REPO_ROOT), str(clone)], check=True)
    env = _environment_without_this_workspace()
    build = subprocess.run(
        ['bash', '-c', 'export AMENT_PREFIX_PATH="$VIRTUAL_ENV" && colcon --log-level error build --base-paths src'],
        cwd=clone, env=env, capture_output=True, text=True, timeout=600,
    )
    assert build.returncode == 0, build.stdout + build.stderr
    for package in PACKAGES:
        assert (clone / 'install' / package / 'share' / package / 'package.xml').is_file()
    for package, names in EXECUTABLES.items():
        for name in names:
            assert os.access(clone / 'install' / package / 'lib' / package / name, os.X_OK), f'{package}/{name}'
    share = clone / 'install' / 'lfo_bringup' / 'share' / 'lfo_bringup'
    assert (share / 'launch' / 'maze_sim.launch.py').is_file()
    assert (share / 'config' / 'dds' / 'fastdds_profile.xml').is_file()

    installed_config = share / 'config'
    start = (
        f'export AMENT_PREFIX_PATH="$VIRTUAL_ENV" && source {clone}/install/setup.bash && '
        f'export AMENT_PREFIX_PATH="$AMENT_PREFIX_PATH:$VIRTUAL_ENV" && '
        f'exec {clone}/install/lfo_bringup/lib/lfo_bringup/cell '
        f'{maze_cell(tmp_path, config_dir=installed_config)} --config-dir {installed_config}'
    )
    cell = processes.start(['bash', '-c', start], name='cell', base_env=env)
    output = cell.wait_for_output('[maze_driver] [INFO]', timeout=30)
    assert "started 'maze_sim'" in output
    assert probe.collect(CLOCK, count=3, timeout=20)
    cell.wait_for_output('motor board answering', timeout=20)
    [image] = probe.collect(CAMERA_IMAGE, timeout=20)
    assert (image.width, image.height, image.encoding) == (640, 480, 'bgr8')
