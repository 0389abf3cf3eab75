"""The task-generic nodes serve both tasks: one short game of the maze and one of air hockey, from the same executables.

Each agent cell (``maze_agent``, ``hockey_agent``) runs as ``cell`` starts it, in synchronous time (the
simulator moves on only when the graph has answered, so a game is the seed's however busy the machine),
and ends when its ``game_report`` has printed the one game it was asked for. The selector, the
controllers, the referee, game_report and scene_markers processes of both are the same installed
executables, told the task by ``task``; what is checked is what they printed and published (the game's
row and totals, the decisions, each task's scene in its own frame), never how long it took. The maze
game is cut short by the referee's ``max_game_s`` (``MAZE_GAME_S``: aborted, its row says so;
``test_maze_agent`` plays one to the goal), the marble moved by the agent's tilts between its start and its end
as the referee's events tell (synchronous time and nice -10 give the cell both cores, so this probe at nice 0 may
discover the selector only after the game and hear nothing but its latched last state: the events are latched
a hundred deep, the decisions one); the hockey agent, its database recognised from the shipped
demonstration, plays the scripted person to the referee's final whistle after ``HOCKEY_GAME_S``.
"""

from __future__ import annotations

import math
from pathlib import Path

import pytest
from visualization_msgs.msg import MarkerArray

from lfo_msgs_py import codecs, frames, topics
from lfo_msgs_py.ros.endpoints import envelope_subscription, subscription
from lfo_msgs_py.values import ActivePrimitive, GameEvent, GameEventKind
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
    events: list[GameEvent] = []
    envelope_subscription(probe.node, topics.MAZE_GAME_EVENTS, GameEvent, events.append)
    subscription(probe.node, topics.PRIMITIVE_ACTIVE, lambda m: decided.append(codecs.envelope_from_msg(m, ActivePrimitive).kind))
    database = tmp_path / 'maze.db'
    write_observed(database)
    maze = maze_cell(tmp_path / 'maze', cell='maze_agent', sim={'games': 1, 'start_delay_s': 2.0, 'time_mode': 'synchronous'},
                     nodes={'primitive_selector': {'database': str(database)}, 'game_report': {'games': 1},
                            'referee': {'max_game_s': MAZE_GAME_S}})
    cell = processes.start([CELL, maze], name='maze')
    assert probe.spin_until(lambda: cell.popen.poll() is not None, 240), cell.output()[-3000:]  # hearing the decisions
    assert cell.wait() == 0, cell.output()[-3000:]
    header, game, total, _mean = _rows(cell.output())
    assert header[:3] == ['game', 'time', '(s)'] and game[0] == '1' and game[-1] == 'NO', game
    assert abs(float(game[1]) - MAZE_GAME_S) < 0.05, game  # aborted at the referee's limit
    assert total[0] == 'total' and total[-1] == '0/1'
    assert probe.spin_until(lambda: frames.BOARD in scenes, 10), scenes
    assert probe.spin_until(lambda: [e.kind for e in events] == [GameEventKind.STARTED, GameEventKind.ABORTED], 10), events
    assert math.dist((events[0].x, events[0].y), (events[1].x, events[1].y)) > 0.02, events  # a level board holds it still
    assert {kind for kind in decided if kind} <= set(MAZE_KINDS), decided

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


def test_scene_markers_draws_each_task_in_its_own_frame(processes: ProcessRunner, probe: GraphProbe) -> None:
    arrays: list[MarkerArray] = []
    subscription(probe.node, topics.SCENE_MARKERS, arrays.append)
    processes.start([executable('lfo_primitives_ros', 'scene_markers'), '--ros-args', '-p', 'task:=hockey'], name='scene')
    assert probe.spin_until(lambda: bool(arrays), 30)
    names = {m.ns for m in arrays[-1].markers[1:]}
    assert names == {'surface', 'centre_line', 'rims', 'goals'} and arrays[-1].markers[1].header.frame_id == frames.TABLE
