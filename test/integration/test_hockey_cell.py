"""The simulated air hockey cell as separate processes: the person plays the baseline through the live graph.

hockey_sim, arm_driver, blob_tracker, the referee and hockey_baseline run as the cell description starts
them, in synchronous time, so the game is the seed's however busy the machine. The simulator plays for
``PLAY_S`` of simulated time; the referee, judging from the camera, ends its game (the final whistle with
the score) a second before, and its goals are the simulator's (ground truth on ``/sim/hockey/game_events``):
the test counts what the graph published, never how long it took. (The baseline blocks most of the person's shots, so waiting for
a goal could take minutes of play.) ``sync_stall_s`` is long: on a loaded machine
the tracker may take longer than the default 0.5 s for a frame, which would be given up and change the game.
"""

from __future__ import annotations

import math
from collections import Counter
from pathlib import Path

import pytest

from lfo_msgs_py import codecs, topics
from lfo_msgs_py.ros.qos import qos_profile
from lfo_msgs_py.values import GameEvent, GameEventKind, IntentLabel
from support.cells import hockey_cell
from support.devices import free_udp_port
from support.ros_graph import GraphProbe, ProcessRunner, executable

pytestmark = pytest.mark.integration
CELL = executable('lfo_bringup', 'cell')
SEED = 0
PLAY_S = 12.0
GAME_S = PLAY_S - 1.0
"""The referee's game: it ends while the simulator still runs, so its final whistle is heard."""


@pytest.mark.timeout(400)
def test_the_person_plays_the_baseline_through_the_graph_to_the_final_whistle(processes: ProcessRunner, probe: GraphProbe,
                                                                             tmp_path: Path) -> None:
    sim = {'time_mode': 'synchronous', 'seed': SEED, 'sync_stall_s': 5.0, 'duration_s': PLAY_S}
    path = hockey_cell(tmp_path, port=free_udp_port(), sim=sim, nodes={'referee': {'game_s': GAME_S}})
    events: list[GameEvent] = []
    truth: list[GameEvent] = []
    intents: list[IntentLabel] = []
    puck: list[object] = []
    paddle: list[tuple[float, float]] = []
    node = probe.node
    for spec, handle in (
            (topics.HOCKEY_GAME_EVENTS, lambda m: events.append(codecs.envelope_from_msg(m, GameEvent))),
            (topics.SIM_HOCKEY_GAME_EVENTS, lambda m: truth.append(codecs.envelope_from_msg(m, GameEvent))),
            (topics.SIM_INTENT, lambda m: intents.append(codecs.envelope_from_msg(m, IntentLabel))),
            (topics.vision_topic('puck'), puck.append),
            (topics.HOCKEY_PADDLE_STATE, lambda m: paddle.append((m.pose.pose.position.x, m.pose.pose.position.y)))):
        node.create_subscription(spec.msg_class(), spec.name, handle, qos_profile(spec))
    cell = processes.start([CELL, path], name='cell')

    def ended() -> bool:
        return any(e.kind is GameEventKind.ENDED for e in truth)

    assert probe.spin_until(lambda: ended() or cell.failed(), 360) and ended(), (cell.popen.poll(), events, truth)
    assert probe.spin_until(lambda: any(e.kind is GameEventKind.ENDED for e in events), 10), events

    # The referee's game: up to its final whistle (a serve the simulator makes after it starts the referee's game 2).
    events = events[:[e.kind for e in events].index(GameEventKind.ENDED) + 1]
    kinds = [e.kind for e in events]
    assert kinds[:2] == [GameEventKind.STARTED, GameEventKind.SERVED]
    goals = [e for e in events if e.kind is GameEventKind.GOAL]
    for goal in goals:  # through a goal opening (the table's 1.948 x 0.25 m)
        assert abs(goal.x) > 0.97 and abs(goal.y) < 0.125, goal
    person = sum(g.detail.startswith('person scored') for g in goals)
    final = events[-1]
    assert final.kind is GameEventKind.ENDED
    assert final.detail == f'full time: robot {len(goals) - person} - person {person}', (final.detail, goals)
    true_goals = [e for e in truth if e.kind is GameEventKind.GOAL and e.stamp_ns < final.stamp_ns]
    assert [g.detail.split(';')[0] for g in goals] == [g.detail.split(';')[0] for g in true_goals], (goals, truth)
    assert sum(e.kind is GameEventKind.SERVED for e in events) == \
        sum(e.kind is GameEventKind.SERVED and e.stamp_ns < final.stamp_ns for e in truth), (events, truth)
    shots = Counter(i.kind for i in intents if i.kind in ('straight_shot', 'bank_shot'))
    assert sum(shots.values()) >= 2, Counter(i.kind for i in intents)
    assert [i.step for i in intents] == list(range(len(intents)))  # none lost, in order
    assert len(puck) >= 5 * 60  # the tracker followed the puck from the head camera, five seconds of frames at least
    xs, ys = zip(*paddle, strict=True)
    assert math.hypot(max(xs) - min(xs), max(ys) - min(ys)) > 0.05  # the baseline's plans moved the arm
