"""The simulated cell's drill scene: the puck put down at rest where a drill asks, a place it cannot be refused."""

from __future__ import annotations

import math

import pytest

from lfo_msgs_py.values import GameEventKind
from lfo_primitives_ros.hockey.table import load_table
from lfo_sim_bridge.hockey.cell import CellParams, SimulatedHockeyCell, hand_aside
from lfo_sim_bridge.hockey.rules import RulesParams
from support.ros_graph import REPO_ROOT

TABLE = load_table(REPO_ROOT / 'config' / 'hockey' / 'table.yaml')


def drill_cell(*, serves: bool = False) -> SimulatedHockeyCell:
    """The kinematic cell (a mallet for the arm), the person resting aside; a second of play."""
    params = CellParams(rules=RulesParams(serves=serves), person_plays=False, person_hand=hand_aside(TABLE))
    cell = SimulatedHockeyCell(TABLE, None, None, camera=None, params=params)
    for _ in range(500):
        cell.step()
    return cell


def test_a_put_puck_rests_where_asked_and_the_persons_mallet_is_aside() -> None:
    cell = drill_cell()
    assert not cell.puck_in_play  # nobody served it
    events = cell.put_puck(-0.68, 0.02)
    assert [e.kind for e in events] == [GameEventKind.SERVED] and (events[0].x, events[0].y) == (-0.68, 0.02)
    for _ in range(250):
        cell.step()
    puck, hand = cell.physics.puck(), cell.physics.person_paddle()
    assert cell.puck_in_play and math.dist((puck.x, puck.y), (-0.68, 0.02)) < 1e-3 and math.hypot(puck.vx, puck.vy) < 0.01
    assert math.dist((hand.x, hand.y), hand_aside(TABLE)) < 0.01


@pytest.mark.parametrize(('place', 'why'), [
    ((math.nan, 0.0), 'not finite'),
    ((-0.7, math.inf), 'not finite'),
    ((-1.2, 0.0), 'not on the table'),
    ((-0.7, 0.5), 'not on the table'),
    (hand_aside(TABLE), "under the person's paddle"),
])
def test_a_place_the_puck_cannot_be_is_refused_saying_why_and_nothing_moves(place: tuple[float, float], why: str) -> None:
    cell = drill_cell()
    before = cell.physics.puck()
    with pytest.raises(ValueError, match=why):
        cell.put_puck(*place)
    assert cell.physics.puck() == before and not cell.puck_in_play


def test_a_put_under_the_robots_paddle_or_during_a_game_is_refused() -> None:
    cell = drill_cell()
    paddle = cell.physics.robot_paddle()
    with pytest.raises(ValueError, match="under the robot's paddle"):
        cell.put_puck(paddle.x + 0.05, paddle.y)
    with pytest.raises(ValueError, match='only in drills'):
        drill_cell(serves=True).put_puck(-0.7, 0.0)
