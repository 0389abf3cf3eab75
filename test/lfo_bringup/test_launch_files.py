"""Launch files declare exactly the nodes `cell` starts, from the same description.

`launch` and `launch_ros` cannot be installed here; the stand-ins in test/stubs record what the
launch file builds, with the real constructors' signatures.
"""

from __future__ import annotations

import importlib.util
import json
import runpy
import sys
from collections.abc import Iterator
from pathlib import Path

import pytest
import yaml

from support.ros_graph import INSTALL, REPO_ROOT, ProcessRunner, executable

LAUNCH_DIR = INSTALL / 'lfo_bringup' / 'share' / 'lfo_bringup' / 'launch'
STUBS = REPO_ROOT / 'test' / 'stubs'
CELLS = sorted(p.stem for p in (REPO_ROOT / 'config' / 'cells').glob('*.yaml'))


@pytest.fixture
def launch_modules(monkeypatch: pytest.MonkeyPatch) -> Iterator[None]:
    if importlib.util.find_spec('launch_ros') is None:
        monkeypatch.syspath_prepend(str(STUBS))
    yield
    for name in [m for m in sys.modules if m == 'launch' or m.startswith(('launch.', 'launch_ros'))]:
        del sys.modules[name]


def test_every_cell_has_an_installed_launch_file() -> None:
    assert CELLS, 'no cell descriptions in config/cells'
    assert sorted(p.name for p in LAUNCH_DIR.glob('*.launch.py')) == [f'{cell}.launch.py' for cell in CELLS]


@pytest.mark.integration
@pytest.mark.parametrize('cell', CELLS)
def test_launch_file_and_cell_start_the_same_nodes(
    cell: str, launch_modules: None, processes: ProcessRunner, monkeypatch: pytest.MonkeyPatch
) -> None:
    # Neither side has a profile chosen by the user, so both must pick the project's.
    monkeypatch.delenv('FASTRTPS_DEFAULT_PROFILES_FILE')
    processes.env.pop('FASTRTPS_DEFAULT_PROFILES_FILE')
    code, output = processes.run([executable('lfo_bringup', 'cell'), cell, '--dry-run', '--json'], name='cell')
    assert code == 0, output
    plan = json.loads(output)

    description = runpy.run_path(str(LAUNCH_DIR / f'{cell}.launch.py'))['generate_launch_description']()
    from launch.actions import SetEnvironmentVariable, Shutdown
    from launch_ros.actions import Node

    [profile] = [e for e in description.entities if isinstance(e, SetEnvironmentVariable)]
    assert (profile.name, profile.value) == ('FASTRTPS_DEFAULT_PROFILES_FILE', plan['env']['FASTRTPS_DEFAULT_PROFILES_FILE'])
    assert Path(profile.value).is_file()

    launched = [
        {
            'name': node.name,
            'package': node.package,
            'executable': node.executable,
            'params_files': node.parameters[:-1],
            'parameters': yaml.safe_load(Path(node.parameters[-1]).read_text())[node.name]['ros__parameters'],
            'remappings': [list(r) for r in node.remappings],
            'required': isinstance(node.on_exit, Shutdown),
            'respawn': node.respawn,
            'respawn_delay': node.respawn_delay,
            'nice': int(node.prefix.removeprefix('nice -n ')) if node.prefix else 0,
        }
        for node in description.entities
        if isinstance(node, Node)
    ]
    started = [{k: v for k, v in node.items() if k != 'command'} for node in plan['nodes']]
    assert launched == started
    assert all(node.output == 'screen' for node in description.entities if isinstance(node, Node))
