"""The scripted demonstrator plays the shipped maze like a skilled person: 20-40 s, never falling."""

from __future__ import annotations

import numpy as np
import pytest

from lfo_msgs_py.values import GameEventKind
from lfo_primitives_ros.maze.driver import Mode
from lfo_primitives_ros.maze.layout import load_layout
from lfo_sim_bridge.maze.demonstrator import Demonstrator, DemonstratorParams
from lfo_sim_bridge.maze.in_process import InProcessMaze
from support.ros_graph import REPO_ROOT

LAYOUT = load_layout(REPO_ROOT / 'config' / 'maze' / 'layouts' / 'serpentine.yaml')


def play(seed: int) -> tuple[list, Demonstrator]:
    """One game through the knobs, the driver in teleop, as a demonstration is recorded."""
    maze = InProcessMaze(LAYOUT, seed=seed)
    maze.level()
    maze.set_mode(Mode.TELEOP)
    player = Demonstrator(LAYOUT, DemonstratorParams(), np.random.default_rng(seed + 1000))
    events = [maze.cell.start_game()]
    player.restart(maze.time_s)
    while events[-1].kind not in (GameEventKind.GOAL, GameEventKind.ABORTED):
        maze.cell.board.knobs = list(player.act(maze.time_s, maze.cell.physics.state))
        for event in maze.step():
            events.append(event)
            if event.kind is GameEventKind.RESUMED:
                player.resume_at(maze.time_s, event.x, event.y)
    return events, player


@pytest.mark.parametrize('seed', range(10))
def test_the_demonstrator_completes_the_maze_in_20_to_40_s_without_falling(seed: int) -> None:
    events, player = play(seed)
    kinds = [e.kind for e in events]
    assert kinds[0] is GameEventKind.STARTED and kinds[-1] is GameEventKind.GOAL
    assert GameEventKind.FELL not in kinds and GameEventKind.STUCK not in kinds
    duration = (events[-1].stamp_ns - events[0].stamp_ns) / 1e9
    assert 20.0 <= duration <= 40.0
    assert {i.kind for i in player.intents} == {'roll_to_corner', 'roll_off_wall', 'guide', 'roll_from_wall', 'leave_corner'}


def test_the_intent_log_follows_the_plan_in_order() -> None:
    _, player = play(0)
    plan = [m.kind for m in LAYOUT.demonstration]
    logged = [i.kind for i in player.intents]
    collapsed = [kind for i, kind in enumerate(plan) if i == 0 or plan[i - 1] != kind]
    assert logged == collapsed
    assert all(a.time_s < b.time_s for a, b in zip(player.intents, player.intents[1:], strict=False))


def test_a_game_is_the_same_for_the_same_seed() -> None:
    assert play(3)[0][-1] == play(3)[0][-1]
