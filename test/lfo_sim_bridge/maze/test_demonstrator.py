"""The scripted demonstrator plays the shipped mazes like a skilled person: 20-45 s, never falling, each plan in
its own style (quick the short way, steady and careful the long way), as a person's games differ."""

from __future__ import annotations

import dataclasses
import itertools

import numpy as np
import pytest

from lfo_msgs_py.values import GameEventKind
from lfo_primitives_ros.maze.layout import load_layout
from lfo_sim_bridge.maze.demonstrator import Demonstrator, DemonstratorParams
from lfo_sim_bridge.maze.play import play_demonstration
from support.ros_graph import REPO_ROOT

LAYOUTS = {name: load_layout(REPO_ROOT / 'config' / 'maze' / 'layouts' / f'{name}.yaml') for name in ('serpentine', 'narrow')}
LAYOUT = LAYOUTS['serpentine']
PRIMITIVES = {'roll_to_corner', 'roll_off_wall', 'guide', 'roll_from_wall', 'leave_corner'}


def play(seed: int, plan: str = '', layout: str = 'serpentine') -> tuple[list, list]:
    game = play_demonstration(LAYOUTS[layout], seed=seed, plan=plan)
    return game.events, game.intents


def seconds(events: list) -> float:
    return (events[-1].stamp_ns - events[0].stamp_ns) / 1e9


@pytest.mark.parametrize(('layout', 'plan', 'seed'), [
    (layout, plan.name, seed) for layout in LAYOUTS for plan in LAYOUTS[layout].demonstrations for seed in range(3)])
def test_the_demonstrator_completes_the_maze_in_20_to_45_s_without_falling(layout: str, plan: str, seed: int) -> None:
    events, intents = play(seed, plan, layout)
    kinds = [e.kind for e in events]
    assert kinds[0] is GameEventKind.STARTED and kinds[-1] is GameEventKind.GOAL
    assert GameEventKind.FELL not in kinds and GameEventKind.STUCK not in kinds
    assert 20.0 <= seconds(events) <= 45.0
    assert {i.kind for i in intents} <= PRIMITIVES


@pytest.mark.parametrize('layout', LAYOUTS)
def test_a_quick_game_the_short_way_a_steady_one_and_a_careful_one_differ_as_a_persons(layout: str) -> None:
    """The paper's person took 23.3, 30.3 and 32.7 s; the narrow layout's long way is about 0.2 m longer."""
    times = {plan.name: [seconds(play(seed, plan.name, layout)[0]) for seed in (5, 6)]
             for plan in LAYOUTS[layout].demonstrations}
    quick, steady, careful = (float(np.mean(times[name])) for name in ('quick', 'steady', 'careful'))
    assert quick < 25.0 and steady > quick + 5.0 and careful > steady + 2.5, times


def test_the_intent_log_follows_the_plan_in_order() -> None:
    _, intents = play(0, 'steady')
    plan = [m.kind for m in LAYOUT.plan('steady').steps]
    logged = [i.kind for i in intents]
    collapsed = [kind for i, kind in enumerate(plan) if i == 0 or plan[i - 1] != kind]
    assert logged == collapsed
    assert all(a.time_s < b.time_s for a, b in itertools.pairwise(intents))


def test_without_a_plan_named_the_games_take_the_plans_in_turn() -> None:
    player = Demonstrator(LAYOUT, DemonstratorParams(), np.random.default_rng(0))
    played = []
    for game in range(4):
        player.restart(float(game))
        played.append((player.played.name, player.params.speed))
    assert [name for name, _ in played] == ['quick', 'steady', 'careful', 'quick']
    assert played[0][1] == dict(LAYOUT.plan('quick').style)['speed']


def test_a_style_naming_no_setting_of_the_demonstrator_is_refused() -> None:
    plan = dataclasses.replace(LAYOUT.demonstrations[0], style=(('sped', 0.05),))
    layout = dataclasses.replace(LAYOUT, demonstrations=(plan,))
    with pytest.raises(ValueError, match="plan 'quick': style names no demonstrator setting sped"):
        Demonstrator(layout, DemonstratorParams(), np.random.default_rng(0))


def test_a_game_is_the_same_for_the_same_seed() -> None:
    assert play(3)[0][-1] == play(3)[0][-1]
