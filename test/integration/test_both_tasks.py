"""The task-generic nodes serve both tasks: one short game of the maze and one of air hockey, from the same executables.

Each agent cell (``maze_agent``, ``hockey_agent``) runs as ``cell`` starts it and ends when its
``game_report`` has printed the one game it was asked for. The selector, the controllers, the referee,
game_report and scene_markers processes of both are the same installed executables, told the task by
``task``; what is checked is what they printed and published (the game's row and totals, the decisions),
never how long it took. The maze game, in synchronous time (the simulator moves on only when the graph has
answered, so a game is the seed's however busy the machine), starts once the agent listens and is cut short
by the referee's ``max_game_s`` (``MAZE_GAME_S``: aborted, its row says so; ``test_maze_agent`` plays one to
the goal); the marble moved by the agent's tilts between its start and its end as the referee logged them.
The maze half reads the cell's log, not the graph: synchronous time and nice -10 give the cell both cores,
so this probe at nice 0 may discover its nodes only after they have gone. The hockey agent, its database
recognised from the shipped demonstration, plays the scripted person to the referee's final whistle after
``HOCKEY_GAME_S``. Each task's scene in its own frame is the last test's.
"""

from __future__ import annotations

import math
import re
from pathlib import Path

import pytest
from visualization_msgs.msg import MarkerArray

from lfo_msgs_py import codecs, frames, topics
from lfo_msgs_py.ros.endpoints import subscription
from lfo_msgs_py.values import ActivePrimitive
from lfo_primitives_ros.hockey.task import KINDS as HOCKEY_KINDS
from lfo_primitives_ros.maze.task import KINDS as MAZE_KINDS
from support.cells import hockey_cell, maze_cell
from support.devices import free_udp_port
from support.primitives import write_observed
from support.ros_graph import REPO_ROOT, GraphProbe, ProcessRunner, executable

pytestmark = pytest.mark.integration
CELL = executable('lfo_bringup', 'cell')
MAZE_GAME_S = 4.0
HOCKEY_GAME_S = 3.0


def _rows(output: str) -> list[list[str]]:
    return [line.split()[1:] for line in output.splitlines() if line.startswith('[game_report]')]


def _referee_positions(output: str) -> dict[str, tuple[float, float]]:
    """Where the referee's log says each game event of game 1 happened, by event."""
    return {kind: (float(x), float(y)) for kind, x, y in
            re.findall(r'\[referee\]: game 1: (\w+) at \((-?[\d.]+), (-?[\d.]+)\) m', output)}


def _scene_frames(probe: GraphProbe) -> list[str]:
    """The frames of every /scene/markers array the probe hears (latched: a late subscriber gets it)."""
    seen: list[str] = []
    subscription(probe.node, topics.SCENE_MARKERS, lambda m: seen.extend(k.header.frame_id for k in m.markers[1:2]))
    return seen


@pytest.mark.timeout(600)
def test_one_game_of_each_task_through_the_same_shared_nodes(processes: ProcessRunner, probe: GraphProbe,
                                                             tmp_path: Path) -> None:
    scenes = _scene_frames(probe)
    decided: list[str] = []
    subscription(probe.node, topics.PRIMITIVE_ACTIVE, lambda m: decided.append(codecs.envelope_from_msg(m, ActivePrimitive).kind))
    database = tmp_path / 'maze.db'
    write_observed(database)
    maze = maze_cell(tmp_path / 'maze', cell='maze_agent', sim={'games': 1, 'start_delay_s': 2.0, 'time_mode': 'synchronous'},
                     nodes={'primitive_selector': {'database': str(database)}, 'game_report': {'games': 1},
                            'referee': {'max_game_s': MAZE_GAME_S}})
    cell = processes.start([CELL, maze], name='maze')
    assert probe.spin_until(lambda: cell.popen.poll() is not None, 240), cell.output()[-3000:]  # hearing the decisions
    assert cell.wait() == 0, cell.output()[-3000:]
    output = cell.output()
    header, game, total, _mean = _rows(output)
    assert header[:3] == ['game', 'time', '(s)'] and game[0] == '1' and game[-1] == 'NO', game
    assert abs(float(game[1]) - MAZE_GAME_S) < 0.05, game  # aborted at the referee's limit
    assert total[0] == 'total' and total[-1] == '0/1'
    positions = _referee_positions(output)
    assert positions.keys() == {'started', 'aborted'}, output[-3000:]
    assert math.dist(positions['started'], positions['aborted']) > 0.02, positions  # a level board holds it still
    assert {kind for kind in decided if kind} <= set(MAZE_KINDS), decided
    assert '[scene_markers]' in output and 'Traceback' not in output

    decided.clear()
    database = tmp_path / 'hockey.db'
    code, output = processes.run([executable('lfo_primitives_ros', 'recognize_demonstrations'), '--task', 'hockey',
                                  str(REPO_ROOT / 'bags' / 'hockey' / 'demo_1'), '--database', str(database)], name='recognize')
    assert code == 0, output
    agent = {'database': str(database)}
    hockey = hockey_cell(tmp_path / 'hockey', port=free_udp_port(), cell='hockey_agent',
                         nodes={'referee': {'game_s': HOCKEY_GAME_S}, 'game_report': {'games': 1},
                                'primitive_selector': agent, 'primitive_controllers': agent})
    cell = processes.start([CELL, hockey], name='hockey')
    assert probe.spin_until(lambda: cell.popen.poll() is not None, 300), cell.output()[-3000:]
    assert cell.wait() == 0, cell.output()[-3000:]
    header, game, total = _rows(cell.output())
    assert header == ['game', 'time', '(s)', 'for', 'against', 'straight', 'bank', 'on', 'target', 'saves'], header
    assert game[:2] == ['1', f'{HOCKEY_GAME_S:.2f}'] and total[0] == 'total', (game, total)
    assert total[-3:] == ['in', '1', 'games'] and int(total[-4]) == int(game[2]) - int(game[3])  # the goal difference
    assert probe.spin_until(lambda: frames.TABLE in scenes, 10), scenes
    assert {kind for kind in decided if kind} <= set(HOCKEY_KINDS) and any(decided), decided
    assert 'Traceback' not in cell.output()


@pytest.mark.parametrize(('task', 'frame', 'names'), [
    ('maze', frames.BOARD, {'board', 'walls', 'holes', 'path', 'start', 'goal'}),
    ('hockey', frames.TABLE, {'surface', 'centre_line', 'rims', 'goals'}),
])
def test_scene_markers_draws_each_task_in_its_own_frame(processes: ProcessRunner, probe: GraphProbe, task: str,
                                                        frame: str, names: set[str]) -> None:
    arrays: list[MarkerArray] = []
    subscription(probe.node, topics.SCENE_MARKERS, arrays.append)
    processes.start([executable('lfo_primitives_ros', 'scene_markers'), '--ros-args', '-p', f'task:={task}'], name='scene')
    assert probe.spin_until(lambda: bool(arrays), 30)
    assert {m.ns for m in arrays[-1].markers[1:]} == names
    assert {m.header.frame_id for m in arrays[-1].markers[1:]} == {frame}
