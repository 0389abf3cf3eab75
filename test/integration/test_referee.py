"""The referee node as a process: game events from what it is shown, bad input counted and never judged."""

from __future__ import annotations

import math

import pytest

from lfo_msgs_py import codecs, frames, topics
from lfo_msgs_py.ros.endpoints import publisher, subscription
from lfo_msgs_py.values import BoardTilt, GameEvent, GameEventKind, ObjectState
from support.primitives import LAYOUT
from support.ros_graph import GraphProbe, ProcessRunner, executable

pytestmark = pytest.mark.integration


def test_the_referee_starts_a_game_from_a_marble_resting_at_the_start_and_counts_what_it_refuses(
        processes: ProcessRunner, probe: GraphProbe) -> None:
    processes.start([executable('lfo_primitives_ros', 'referee')], name='referee')
    marble, joints = publisher(probe.node, topics.vision_topic('marble')), publisher(probe.node, topics.MAZE_JOINT_STATES)
    events: list[GameEvent] = []
    subscription(probe.node, topics.MAZE_GAME_EVENTS, lambda m: events.append(codecs.envelope_from_msg(m, GameEvent)))
    assert probe.spin_until(lambda: marble.get_subscription_count() > 0 and joints.get_subscription_count() > 0, 20)

    def show(t: float, x: float, y: float, frame_id: str = frames.BOARD) -> None:
        stamp = round(t * 1e9)
        joints.publish(codecs.board_tilt_to_msg(BoardTilt(stamp_ns=stamp, x=0.0, y=0.0)))
        marble.publish(codecs.object_state_to_msg(ObjectState(stamp_ns=stamp, frame_id=frame_id, object_name='marble',
                                                              x=x, y=y, vx=0.0, vy=0.0)))
        probe.spin_until(lambda: False, 0.01)

    x, y = LAYOUT.start
    show(0.5, math.nan, y)  # does not decode: counted as malformed
    show(0.6, x, y, frame_id='camera_optical_frame')  # another frame: rejected
    for i in range(12):  # 0.2 s at rest at the start, at 60 Hz
        show(1.0 + i / 60, x, y)
    assert probe.spin_until(lambda: bool(events), 10), 'no game started'
    [started] = events
    assert (started.kind, started.game, started.stamp_ns) == (GameEventKind.STARTED, 1, 1_000_000_000)
    status = probe.diagnostic('referee: games')
    assert status['judged started'] == '1' and status['phase'] == 'playing', status
    assert status['malformed /vision/marble'] == '1' and status['rejected wrong_frame'] == '1', status
