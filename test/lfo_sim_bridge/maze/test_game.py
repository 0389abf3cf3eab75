"""The simulator's own judgement of its games, and the person's hand that puts a failed marble back."""

from __future__ import annotations

import math

import pytest

from lfo_msgs_py.values import GameEventKind
from lfo_primitives_ros.maze.layout import load_layout
from lfo_sim_bridge.maze.cell import CellParams, SimulatedMazeCell
from lfo_sim_bridge.maze.game import HandParams
from support.ros_graph import REPO_ROOT

LAYOUT = load_layout(REPO_ROOT / 'config' / 'maze' / 'layouts' / 'serpentine.yaml')
K = GameEventKind


def _fall(hand: HandParams) -> tuple[SimulatedMazeCell, list, list[bool]]:
    """A game whose marble is dropped into a hole; the events of the next 3 s and whether the marble was on the board."""
    cell = SimulatedMazeCell(LAYOUT, CellParams(hand=hand), seed=0)
    events = [cell.start_game()]
    hole = LAYOUT.holes[1]
    cell.physics.place(hole.x, hole.y + hole.radius * 0.5)
    on_board = []
    for _ in range(3 * 240):
        events += cell.step()[1]
        on_board.append(cell.marble_on_board)
    return cell, events, on_board


def test_a_hand_that_takes_time_holds_the_fallen_marble_off_the_board_then_puts_it_back_at_rest() -> None:
    cell, events, on_board = _fall(HandParams(time_s=2.0))
    assert [e.kind for e in events] == [K.STARTED, K.FELL, K.RESUMED]
    fell, resumed = events[1:]
    assert resumed.stamp_ns - fell.stamp_ns == round(2.0 * 1e9)
    assert on_board.count(False) == 2 * 240 and on_board[-1]
    assert (cell.physics.x, cell.physics.y, cell.physics.vx, cell.physics.vy) == (resumed.x, resumed.y, 0.0, 0.0)
    assert LAYOUT.free(resumed.x, resumed.y) and LAYOUT.hole_at(fell.x, fell.y) is not None


def test_the_in_process_hand_puts_the_marble_back_at_once() -> None:
    _, events, on_board = _fall(HandParams())
    assert [e.kind for e in events] == [K.STARTED, K.FELL, K.RESUMED]
    assert events[1].stamp_ns == events[2].stamp_ns and all(on_board)


def test_a_persons_hand_never_puts_the_marble_into_the_goal() -> None:
    goal = LAYOUT.goal
    near_end = LAYOUT.path.length - 0.005
    for hand, inside in ((HandParams(), True), (HandParams(time_s=2.0, short_of_goal=True), False)):
        x, y, s = SimulatedMazeCell(LAYOUT, CellParams(hand=hand), seed=0).referee.resume_point(near_end)
        assert (math.hypot(x - goal.x, y - goal.y) < goal.radius) is inside
        assert LAYOUT.free(x, y) and s == pytest.approx(LAYOUT.path.progress(x, y), abs=1e-6)
