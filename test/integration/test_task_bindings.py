"""Every node the tasks share takes its task from ``task``: it starts for each task and refuses a task it does not know."""

from __future__ import annotations

import signal
from pathlib import Path

import pytest

from support.primitives import empty_database, write_observed
from support.ros_graph import GraphProbe, ProcessRunner, executable

pytestmark = pytest.mark.integration
PACKAGE = 'lfo_primitives_ros'


def _arguments(name: str, tmp_path: Path, task: str = 'maze') -> list[str]:
    """What each shared node needs besides its task to start (a hockey database is an empty one of the task)."""
    tmp_path.mkdir(parents=True, exist_ok=True)
    database = tmp_path / 'observed.db'
    if name in ('primitive_selector', 'practice_learner'):
        if task == 'maze':
            write_observed(database)
        else:
            empty_database(database, task)
    return {
        'primitive_selector': ['-p', f'database:={database}', '-p', f'weights:={[1.0] * 6}'],
        'practice_learner': ['-p', f'database:={database}'],
        'primitive_recognizer': ['-p', f'database:={database}'],
        'primitive_controller': ['-p', f"kind:={'guide' if task == 'maze' else 'idle'}"],
        'bag_record': ['-p', f'output:={tmp_path / "bag"}'],
    }.get(name, [])


SHARED = ('primitive_selector', 'primitive_controller', 'primitive_controllers', 'primitive_recognizer',
          'practice_learner', 'game_report', 'bag_record', 'scene_markers', 'referee')
NODE_NAMES = {'primitive_controllers': 'guide_controller'}


def test_every_shared_node_starts_for_each_task_and_stops_cleanly(processes: ProcessRunner, probe: GraphProbe,
                                                                  tmp_path: Path) -> None:
    """All at once (each in its own folder, the hockey ones renamed), so the suite pays for one start-up, not eighteen."""
    nodes = {name: processes.start([executable(PACKAGE, name), '--ros-args', '-p', 'task:=maze',
                                    *_arguments(name, tmp_path / name)], name=name) for name in SHARED}
    for name in SHARED:  # primitive_controllers' nodes are named by the hockey kinds (<kind>_controller): no clash
        rename = [] if name == 'primitive_controllers' else ['-r', f'__node:=hockey_{name}']
        nodes[f'hockey_{name}'] = processes.start([executable(PACKAGE, name), '--ros-args', '-p', 'task:=hockey', *rename,
                                                  *_arguments(name, tmp_path / f'hockey_{name}', 'hockey')],
                                                 name=f'hockey_{name}')
    expected = {NODE_NAMES.get(name, name) for name in SHARED} | {f'hockey_{name}' for name in SHARED} - \
        {'hockey_primitive_controllers'} | {'straight_shot_controller'}
    up = probe.spin_until(lambda: expected <= set(probe.node.get_node_names())
                          or any(node.popen.poll() is not None for node in nodes.values()), 90)
    for name, node in nodes.items():
        assert up and node.popen.poll() is None, f'{name}:\n{node.output()}'
        node.signal(signal.SIGINT)
    for name, node in nodes.items():
        assert node.wait(30) == 0, f'{name}:\n{node.output()}'
        assert 'Traceback' not in node.output(), name


def test_every_shared_node_refuses_an_unknown_task_naming_the_known_ones(processes: ProcessRunner,
                                                                          tmp_path: Path) -> None:
    nodes = {name: processes.start([executable(PACKAGE, name), '--ros-args', '-p', 'task:=pinball',
                                    *_arguments(name, tmp_path / name)], name=name) for name in SHARED}
    for name, node in nodes.items():
        assert node.wait(60) == 2, f'{name}:\n{node.output()}'
        assert "parameter 'task': 'pinball' is not one of hockey, maze" in node.output(), name
        assert 'Traceback' not in node.output(), name


def test_recognize_demonstrations_refuses_an_unknown_task(processes: ProcessRunner, tmp_path: Path) -> None:
    code, output = processes.run([executable(PACKAGE, 'recognize_demonstrations'), '--task', 'pinball', 'bag',
                                  '--database', str(tmp_path / 'x.db')], name='recognize')
    assert code == 2 and "invalid choice: 'pinball'" in output and 'Traceback' not in output
