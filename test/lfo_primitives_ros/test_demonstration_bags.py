"""The shipped demonstration bags: standard rosbag2, what a real cell records, from the demonstrator."""

from __future__ import annotations

from collections import Counter

import pytest

from lfo_msgs_py import codecs
from lfo_msgs_py.values import GameEvent, GameEventKind, IntentLabel
from lfo_primitives_ros.bags.store import open_bag, read_messages
from support.ros_graph import REPO_ROOT

BAGS = sorted((REPO_ROOT / 'bags' / 'maze').glob('demo_*'))
PRIMITIVES = {'roll_to_corner', 'roll_off_wall', 'guide', 'roll_from_wall', 'leave_corner'}


def _decode(message, cls):
    from rclpy.serialization import deserialize_message
    from std_msgs.msg import String

    return codecs.envelope_from_msg(deserialize_message(message.data, String), cls)


def test_three_demonstrations_are_shipped() -> None:
    assert [bag.name for bag in BAGS] == ['demo_1', 'demo_2', 'demo_3']
    assert sum(f.stat().st_size for bag in BAGS for f in bag.iterdir()) < 15e6


@pytest.mark.parametrize('bag', BAGS, ids=lambda b: b.name)
def test_a_bag_holds_one_demonstrated_game_and_says_where_it_came_from(bag) -> None:
    info = open_bag(bag)
    assert info.custom_data['origin'] == 'scripted demonstrator (simulation)'
    messages = list(read_messages(info))
    counts = Counter(m.topic for m in messages)
    duration = (info.end_ns - info.start_ns) / 1e9
    assert counts['/vision/marble'] > 55 * duration * 0.9  # 60 Hz vision, almost every frame
    assert counts['/maze/joint_states'] > 200 * duration and counts['/maze/knobs'] > 200 * duration
    events = [_decode(m, GameEvent) for m in messages if m.topic == '/maze/game_events']
    assert [e.kind for e in events] == [GameEventKind.STARTED, GameEventKind.GOAL]
    assert 20.0 <= (events[1].stamp_ns - events[0].stamp_ns) / 1e9 <= 40.0
    intents = [_decode(m, IntentLabel) for m in messages if m.topic == '/sim/demonstrator/intent']
    assert {i.kind for i in intents} == PRIMITIVES
