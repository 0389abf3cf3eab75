"""The scripted demonstrator plays the shipped maze like a skilled person: 20-40 s, never falling."""

from __future__ import annotations

import itertools

import pytest

from lfo_msgs_py.values import GameEventKind
from lfo_primitives_ros.maze.layout import load_layout
from lfo_sim_bridge.maze.play import play_demonstration
from support.ros_graph import REPO_ROOT

LAYOUT = load_layout(REPO_ROOT / 'config' / 'maze' / 'layouts' / 'serpentine.yaml')


def play(seed: int) -> tuple[list, list]:
    game = play_demonstration(LAYOUT, seed=seed)
    return game.events, game.intents


@pytest.mark.parametrize('seed', range(10))
def test_the_demonstrator_completes_the_maze_in_20_to_40_s_without_falling(seed: int) -> None:
    events, intents = play(seed)
    kinds = [e.kind for e in events]
    assert kinds[0] is GameEventKind.STARTED and kinds[-1] is GameEventKind.GOAL
    assert GameEventKind.FELL not in kinds and GameEventKind.STUCK not in kinds
    duration = (events[-1].stamp_ns - events[0].stamp_ns) / 1e9
    assert 20.0 <= duration <= 40.0
    assert {i.kind for i in intents} == {'roll_to_corner', 'roll_off_wall', 'guide', 'roll_from_wall', 'leave_corner'}


def test_the_intent_log_follows_the_plan_in_order() -> None:
    _, intents = play(0)
    plan = [m.kind for m in LAYOUT.demonstration]
    logged = [i.kind for i in intents]
    collapsed = [kind for i, kind in enumerate(plan) if i == 0 or plan[i - 1] != kind]
    assert logged == collapsed
    assert all(a.time_s < b.time_s for a, b in itertools.pairwise(intents))


def test_a_game_is_the_same_for_the_same_seed() -> None:
    assert play(3)[0][-1] == play(3)[0][-1]
