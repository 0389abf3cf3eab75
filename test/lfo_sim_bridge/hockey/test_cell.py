"""The simulated cell: the drill scene (the puck put down at rest where a drill asks, a place it cannot be refused), and
several quiet periods at once are what as many single periods are."""

from __future__ import annotations

import math

import pytest

from lfo_msgs_py.values import GameEventKind
from lfo_primitives_ros.hockey.table import load_table
from lfo_sim_bridge.hockey.cell import CellParams, SimulatedHockeyCell, Snapshot, hand_aside
from lfo_sim_bridge.hockey.rules import ROBOT, RulesParams
from support.ros_graph import REPO_ROOT

TABLE = load_table(REPO_ROOT / 'config' / 'hockey' / 'table.yaml')
PARAMS = CellParams(person_plays=False, keep_contacts=True, rules=RulesParams(first_server=ROBOT))


def served(seed: int) -> SimulatedHockeyCell:
    cell = SimulatedHockeyCell(TABLE, None, None, camera=None, params=PARAMS, seed=seed)
    cell.step()
    cell.physics.place_puck(-0.6, 0.3, 1.2, 1.5)  # towards the side rim: a bounce inside a frame
    return cell


def frames(cell: SimulatedHockeyCell, until_s: float, *, quietly: bool) -> tuple[list[Snapshot], int]:
    seen, blocks = [], 0
    while cell.time_s < until_s:
        periods = cell.quiet_periods(until_s) if quietly else 0
        if periods:
            events, snapshot = cell.step_quietly(periods)
            blocks += 1
        else:
            events, snapshot = cell.step()
        assert not events
        if snapshot is not None:
            seen.append(snapshot)
    return seen, blocks


def test_quiet_periods_taken_at_once_give_the_frames_and_impacts_of_single_periods() -> None:
    one, two = served(4), served(4)
    single, _ = frames(one, 0.5, quietly=False)
    bulk, blocks = frames(two, 0.5, quietly=True)
    assert blocks > 10
    assert [(s.time_s, s.puck, s.robot_paddle, s.person_paddle) for s in bulk] == \
        [(s.time_s, s.puck, s.robot_paddle, s.person_paddle) for s in single]
    assert two.record.contacts == one.record.contacts and any(c.kind == 'rim' for c in one.record.contacts)
    assert (two.periods, two.time_s) == (one.periods, one.time_s)


def test_no_quiet_periods_near_the_centre_line_or_past_the_bound() -> None:
    cell = served(1)
    assert cell.quiet_periods(10.0) >= 2
    assert cell.quiet_periods(cell.time_s + 0.004) == 0
    cell.physics.place_puck(-0.02, 0.0, 1.0, 0.0)
    assert cell.quiet_periods(10.0) == 0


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
