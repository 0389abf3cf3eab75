"""The shipped demonstration bags: standard rosbag2, what a real cell records, from the demonstrator.

The maze's: three games per layout, as a person's differ: quick the short way, steady and careful the long way.
The hockey's: over ten minutes of the scripted person's play in under 30 MB.
"""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass
from pathlib import Path

import pytest

from lfo_msgs_py import codecs
from lfo_msgs_py.values import GameEvent, GameEventKind, IntentLabel
from lfo_primitives_ros.bags.store import BagInfo, open_bag, read_messages
from lfo_primitives_ros.bindings import load_task
from lfo_primitives_ros.hockey import task as hockey
from support.ros_graph import REPO_ROOT

MAZE_FOLDERS = {'serpentine': REPO_ROOT / 'bags' / 'maze', 'narrow': REPO_ROOT / 'bags' / 'maze_narrow'}
BAGS = [bag for folder in MAZE_FOLDERS.values() for bag in sorted(folder.glob('demo_*'))]
PRIMITIVES = {'roll_to_corner', 'roll_off_wall', 'guide', 'roll_from_wall', 'leave_corner'}


def _decode(message, cls):
    from rclpy.serialization import deserialize_message
    from std_msgs.msg import String

    return codecs.envelope_from_msg(deserialize_message(message.data, String), cls)


def test_three_demonstrations_are_shipped_per_layout() -> None:
    for folder in MAZE_FOLDERS.values():
        assert [bag.name for bag in sorted(folder.glob('demo_*'))] == ['demo_1', 'demo_2', 'demo_3'], folder
        assert sum(f.stat().st_size for bag in folder.glob('demo_*') for f in bag.iterdir()) < 15e6


def _game_seconds(bag: Path) -> float:
    events = [_decode(m, GameEvent) for m in read_messages(open_bag(bag), topics=['/maze/game_events'])]
    return (events[-1].stamp_ns - events[0].stamp_ns) / 1e9


@pytest.mark.parametrize('layout', MAZE_FOLDERS)
def test_the_games_differ_as_a_persons_quick_the_short_way_careful_the_long(layout: str) -> None:
    """The paper's person took 23.3, 30.3 and 32.7 s; the narrow layout's long way is about 0.2 m longer."""
    bags = sorted(MAZE_FOLDERS[layout].glob('demo_*'))
    descriptions = [open_bag(bag).custom_data['description'] for bag in bags]
    for description, plan in zip(descriptions, ("'quick' (short way", "'steady' (long way", "'careful' (long way"),
                                 strict=True):
        assert f'layout {layout}, plan {plan}' in description
    quick, steady, careful = (_game_seconds(bag) for bag in bags)
    assert quick < 25.0 and steady > quick + 5.0 and careful > steady + 2.5, (quick, steady, careful)


@pytest.mark.parametrize('bag', BAGS, ids=lambda b: f'{b.parent.name}/{b.name}')
def test_a_bag_holds_one_demonstrated_game_and_says_where_it_came_from(bag) -> None:
    info = open_bag(bag)
    assert info.custom_data['origin'] == 'scripted demonstrator (simulation)'
    messages = list(read_messages(info))
    counts = Counter(m.topic for m in messages)
    duration = (info.end_ns - info.start_ns) / 1e9
    events = [_decode(m, GameEvent) for m in messages if m.topic == '/maze/game_events']
    assert [e.kind for e in events] == [GameEventKind.STARTED, GameEventKind.GOAL]
    game = (events[1].stamp_ns - events[0].stamp_ns) / 1e9
    assert 20.0 <= game <= 45.0
    assert counts['/vision/marble'] > 55 * game * 0.9  # 60 Hz vision during the game (the marble is off the board before)
    assert counts['/maze/joint_states'] > 200 * duration and counts['/maze/knobs'] > 200 * duration
    intents = [_decode(m, IntentLabel) for m in messages if m.topic == '/sim/demonstrator/intent']
    assert {i.kind for i in intents} <= PRIMITIVES
    # Recorded from before the game began (bag_record once came up 1.8 s into a game on a busy machine).
    assert min(m.timestamp_ns for m in messages if m.timestamp_ns > 0) <= events[0].stamp_ns


@pytest.mark.parametrize('folder', MAZE_FOLDERS.values(), ids=list(MAZE_FOLDERS))
def test_each_layouts_bags_hold_every_primitive_among_them(folder: Path) -> None:
    intents = [_decode(m, IntentLabel) for bag in folder.glob('demo_*')
               for m in read_messages(open_bag(bag), topics=['/sim/demonstrator/intent'])]
    assert {i.kind for i in intents} == PRIMITIVES


HOCKEY_BAGS = sorted((REPO_ROOT / 'bags' / 'hockey').glob('demo_*'))
INTENT = '/sim/demonstrator/intent'


@dataclass(frozen=True)
class HockeyBag:
    info: BagInfo
    size: int
    events: list[GameEvent]
    intents: list[IntentLabel]

    @property
    def duration_s(self) -> float:
        return (self.info.end_ns - self.info.start_ns) / 1e9


def _size(bag: Path) -> int:
    return sum(f.stat().st_size for f in bag.iterdir())


@pytest.fixture(scope='module')
def hockey_bags() -> list[HockeyBag]:
    """Each bag checked whole once (open_bag reads every chunk), its events and labels decoded."""
    bags = []
    for bag in HOCKEY_BAGS:
        info = open_bag(bag)
        messages = list(read_messages(info, topics=['/hockey/game_events', INTENT]))
        bags.append(HockeyBag(info, _size(bag), [_decode(m, GameEvent) for m in messages if m.topic != INTENT],
                              [_decode(m, IntentLabel) for m in messages if m.topic == INTENT]))
    return bags


def test_over_ten_minutes_of_hockey_are_shipped_in_under_30_mb(hockey_bags: list[HockeyBag]) -> None:
    assert [bag.name for bag in HOCKEY_BAGS] == [f'demo_{seed}' for seed in range(1, len(HOCKEY_BAGS) + 1)]
    assert sum(bag.duration_s for bag in hockey_bags) >= 600.0
    assert sum(bag.size for bag in hockey_bags) < 30e6


def test_each_hockey_bag_is_what_a_real_cell_records_of_the_scripted_person(hockey_bags: list[HockeyBag]) -> None:
    wanted = {*load_task('hockey').demonstration_topics, INTENT}
    for bag in hockey_bags:
        info, seconds = bag.info, bag.duration_s
        assert info.custom_data['origin'] == 'scripted person (simulation)', info.path
        assert set(info.topics) == wanted, info.path
        assert info.counts['/vision/puck'] > 45 * seconds and info.counts['/vision/person_paddle'] > 45 * seconds  # of 60 Hz
        # The arm's states at arm_driver's 100 Hz, not the controller's 500 Hz (the bags' size).
        for topic in ('/hockey/joint_states', '/hockey/paddle_state'):
            assert 95 * seconds <= info.counts[topic] <= 101 * seconds, (info.path, topic)
        kinds = [event.kind for event in bag.events]
        # The referee's games (60 s to the whistle) in the person's continuous play: at least one whole, the last
        # maybe cut by the bag's end.
        assert kinds[0] is GameEventKind.STARTED and GameEventKind.ENDED in kinds, (info.path, kinds)
        assert GameEventKind.SERVED in kinds


def test_the_hockey_labels_hold_every_primitive_and_the_persons_shots(hockey_bags: list[HockeyBag]) -> None:
    """Recognition is checked against these: every kind, and (as in the paper) many more bank than straight shots."""
    labels = Counter(label.kind for bag in hockey_bags for label in bag.intents)
    assert set(labels) == set(hockey.KINDS)
    assert labels['straight_shot'] >= 20 and labels['bank_shot'] > 2 * labels['straight_shot']
    # Every kind at least once; Defend Goal and Slow Puck only a few times, as the baseline at the other end
    # seldom shoots and leaves few slow pucks the person cannot shoot (the closing note of issue 13 says so).
    assert min(labels.values()) >= 1, labels
    for bag in hockey_bags:
        stamps = [label.stamp_ns for label in bag.intents]
        assert stamps == sorted(stamps) and [label.step for label in bag.intents] == list(range(len(stamps)))
