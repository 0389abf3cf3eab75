"""The observation-only agent as separate processes: it plays, one controller at a time, safely."""

from __future__ import annotations

import sqlite3
from pathlib import Path

import pytest
from nav_msgs.msg import Odometry
from std_msgs.msg import Float64MultiArray

from lfo_msgs_py import codecs, frames, topics
from lfo_msgs_py.ros.endpoints import publisher, subscription
from lfo_msgs_py.values import ActivePrimitive, GameEvent, GameEventKind, ObjectState, OutcomeResult, PrimitiveOutcome
from lfo_primitives_ros.framework.database import Environment, PrimitiveDatabase
from support.cells import maze_cell
from support.primitives import BAGS, LAYOUT, empty_database, recognised, write_observed
from support.ros_graph import GraphProbe, ProcessRunner, executable

pytestmark = pytest.mark.integration
CELL = executable('lfo_bringup', 'cell')
SELECTOR = executable('lfo_primitives_ros', 'primitive_selector')
CONTROLLERS = executable('lfo_primitives_ros', 'primitive_controllers')
RECOGNIZER = executable('lfo_primitives_ros', 'primitive_recognizer')
PLAY = executable('lfo_primitives_ros', 'bag_play')
MAX_TILT = 0.03  # config/maze/agent.yaml


def _agent_cell(tmp_path: Path, database: Path, *, games: int) -> Path:
    return maze_cell(tmp_path, cell='maze_agent', sim={'games': games, 'start_delay_s': 2.0},
                     nodes={'primitive_selector': {'database': str(database)}, 'game_report': {'games': games}})


def test_the_agent_plays_a_game_to_the_goal_from_what_it_observed(processes: ProcessRunner, tmp_path: Path) -> None:
    database = tmp_path / 'observed.db'
    write_observed(database)
    cell = processes.start([CELL, _agent_cell(tmp_path, database, games=1)], name='cell')
    assert cell.wait(150) == 0, cell.output()[-3000:]
    rows = [line for line in cell.output().splitlines() if line.startswith('[game_report]')]
    game = rows[1].split()
    assert game[1] == '1' and game[-1] == 'yes', rows
    assert float(game[2]) < 40.0 and game[3] == '0', rows  # time (s), falls
    assert any(line.split()[1] == 'total' for line in rows)


def _marble(t: float, x: float, y: float, vx: float, vy: float) -> Odometry:
    return codecs.object_state_to_msg(ObjectState(stamp_ns=round(t * 1e9), frame_id=frames.BOARD, object_name='marble',
                                                  x=x, y=y, vx=vx, vy=vy))


def test_only_the_active_controller_commands_and_it_reports_how_its_primitive_ended(
        processes: ProcessRunner, probe: GraphProbe) -> None:
    processes.start([CONTROLLERS], name='controllers')
    active = publisher(probe.node, topics.PRIMITIVE_ACTIVE)
    marble = publisher(probe.node, topics.vision_topic('marble'))
    commands: list[tuple[float, float]] = []
    outcomes: list[PrimitiveOutcome] = []
    subscription(probe.node, topics.MAZE_TILT_COMMANDS, lambda m: commands.append((m.data[0], m.data[1])))
    subscription(probe.node, topics.PRIMITIVE_STATUS,
                 lambda m: outcomes.append(codecs.envelope_from_msg(m, PrimitiveOutcome)))
    assert probe.spin_until(lambda: active.get_subscription_count() >= 5 and marble.get_subscription_count() >= 1, 20)

    def play(seconds: float, start: float, path) -> int:
        sent = 0
        for i in range(round(seconds * 60)):
            t = start + i / 60
            marble.publish(_marble(t, *path(t)))
            sent += 1
            probe.spin_until(lambda: False, 1 / 60)
        probe.spin_until(lambda: False, 0.3)
        return sent

    def free(t: float) -> tuple[float, float, float, float]:
        return (-0.03 + 0.03 * (t - int(t)), 0.0, 0.03, 0.0)  # in the middle lane, touching nothing

    sent = play(1.0, 0.0, free)
    assert commands == [], 'a controller commanded with no primitive active'

    guide = ActivePrimitive(stamp_ns=10 * 10**9, sequence=1, kind='guide',
                            sub_goal={'x': 0.05, 'y': 0.0, 'vx': 0.03, 'vy': 0.0, 'via_x': 0.0, 'via_y': 0.0})
    active.publish(codecs.envelope_to_msg(guide))
    sent = play(1.0, 10.0, free)
    assert 0.8 * sent <= len(commands) <= sent, f'{len(commands)} commands for {sent} observations: one controller only'
    assert all(abs(x) <= MAX_TILT and abs(y) <= MAX_TILT for x, y in commands)
    assert outcomes == []

    # The marble reaches the lower inner wall and rolls on it: a guide is complete at a lasting touch.
    on_wall = LAYOUT.walls[5].y_max + LAYOUT.marble_radius
    play(0.5, 11.0, lambda t: (0.0 + 0.03 * (t - 11), on_wall, 0.03, 0.0))
    assert [(o.sequence, o.kind, o.result) for o in outcomes] == [(1, 'guide', OutcomeResult.COMPLETED)]
    before = len(commands)
    play(0.5, 11.5, lambda t: (0.015 + 0.03 * (t - 11.5), on_wall, 0.03, 0.0))
    assert len(commands) == before, 'the controller went on commanding after its primitive ended'

    # A primitive the selector does not end in time ends itself, and idle silences everyone.
    active.publish(codecs.envelope_to_msg(ActivePrimitive(stamp_ns=12 * 10**9, sequence=2, kind='roll_from_wall',
                                                          sub_goal={'x': 0.05, 'y': -0.02, 'vx': 0.03, 'vy': 0.02,
                                                                    'bx': 0.0, 'by': 0.0}, time_limit_s=0.3)))
    play(1.2, 12.0, lambda t: (0.03, on_wall, 0.03, 0.0))
    assert [(o.sequence, o.result) for o in outcomes[1:]] == [(2, OutcomeResult.TIMED_OUT)]
    active.publish(codecs.envelope_to_msg(ActivePrimitive(stamp_ns=13 * 10**9, sequence=3, kind='')))
    probe.spin_until(lambda: False, 0.3)
    before = len(commands)
    play(0.5, 13.5, lambda t: (0.03, on_wall, 0.03, 0.0))
    assert len(commands) == before
    assert len(outcomes) == 2, 'a primitive taken away is reported by whoever took it, not by the controller'


def test_an_empty_database_holds_the_board_level_until_points_arrive(
        processes: ProcessRunner, probe: GraphProbe, tmp_path: Path) -> None:
    database = tmp_path / 'observed.db'
    empty_database(database, 'maze')
    tilts: list[tuple[float, float]] = []
    commands: list[Float64MultiArray] = []
    active: list[ActivePrimitive] = []
    events: list[GameEvent] = []
    subscription(probe.node, topics.MAZE_JOINT_STATES, lambda m: tilts.append(tuple(m.position)))
    subscription(probe.node, topics.MAZE_TILT_COMMANDS, commands.append)
    subscription(probe.node, topics.PRIMITIVE_ACTIVE, lambda m: active.append(codecs.envelope_from_msg(m, ActivePrimitive)))
    subscription(probe.node, topics.MAZE_GAME_EVENTS, lambda m: events.append(codecs.envelope_from_msg(m, GameEvent)))
    processes.start([CELL, _agent_cell(tmp_path, database, games=0)], name='cell')
    assert probe.spin_until(lambda: any(e.kind is GameEventKind.STARTED for e in events), 60)
    status = probe.diagnostic('primitive_selector: selection')
    assert status['level'] == bytes([2]) and 'empty' in status['message'], status
    tilts.clear()
    probe.spin_until(lambda: False, 4.0)
    assert tilts and max(max(abs(x), abs(y)) for x, y in tilts) < 1e-3, 'the board moved with nothing to decide from'
    assert commands == [] and all(a.kind == '' for a in active)

    write_observed(database)  # the recogniser's work arriving while the cell runs
    assert probe.spin_until(lambda: any(a.kind for a in active), 15), 'the selector did not pick up the new points'
    assert probe.spin_until(lambda: len(commands) > 10, 10)


def test_a_file_that_is_not_a_maze_primitive_database_of_this_layout_stops_the_selector_naming_it(processes: ProcessRunner,
                                                                                   tmp_path: Path) -> None:
    other = tmp_path / 'other.db'
    sqlite3.connect(other).execute('CREATE TABLE t (x)').connection.commit()
    hockey = tmp_path / 'hockey.db'
    PrimitiveDatabase(hockey, create=True, task='hockey').close()
    narrow, unrecorded = tmp_path / 'narrow.db', tmp_path / 'unrecorded.db'
    PrimitiveDatabase(narrow, create=True, task='maze', environment=Environment(name='narrow.yaml', sha256='0' * 64)).close()
    PrimitiveDatabase(unrecorded, create=True, task='maze').close()
    another_layout = "was built for 'narrow.yaml' (sha256 000000000000), not for 'serpentine.yaml'"
    for path, reason in ((other, 'not a primitive database'), (tmp_path / 'missing.db', 'no primitive database at'),
                         (hockey, "of the task 'hockey', not of 'maze'"), (narrow, another_layout),
                         (unrecorded, 'records no layout or table it was built for')):
        code, output = processes.run([SELECTOR, '--ros-args', '-p', f'database:={path}', '-p',
                                      'weights:=[1.0, 1.0, 0.25, 0.25, 1.0, 1.0]'], name='selector')
        assert code == 2, output
        assert str(path) in output and reason in output and 'Traceback' not in output
    code, output = processes.run([RECOGNIZER, '--ros-args', '-p', f'database:={narrow}'], name='recognizer')
    assert code == 2 and another_layout in output and 'Traceback' not in output, output


def test_the_recognizer_finds_in_a_replayed_bag_what_the_command_finds_in_the_file(
        processes: ProcessRunner, probe: GraphProbe, tmp_path: Path) -> None:
    database = tmp_path / 'live.db'
    replayed = ['/vision/marble', '/maze/joint_states', '/maze/game_events']
    recognizer = processes.start([RECOGNIZER, '--ros-args', '-p', f'database:={database}'], name='recognizer')
    recognizer.wait_for_output('recognising maze play into', timeout=30)
    assert probe.spin_until(lambda: all(probe.node.count_subscribers(topic) for topic in replayed), 30)  # discovered
    code, output = processes.run([PLAY, '--ros-args', '-p', f'bag:={BAGS[0]}', '-p', 'rate:=2.0', '-p',
                                  f'topics:={replayed}', '-p', 'wait_for_subscribers_s:=60.0'], name='play', timeout=120)
    assert code == 0, output
    expected = [i.kind for i in recognised(BAGS[0]).instances]

    def live() -> list[str]:
        with PrimitiveDatabase(database) as db:
            points = db.snapshot()
        return [points.kind_names[code] for code in points.kinds]

    # The last instances end with the bag's last messages: wait until as many are committed, then compare.
    assert probe.spin_until(lambda: len(live()) >= len(expected), 30), live()
    assert live() == expected
