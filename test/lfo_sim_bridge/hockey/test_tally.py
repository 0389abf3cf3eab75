"""The robot's shots from ground truth: when what follows a shot settles it, how it is counted, and the live graph's
measure of a crossing from frames against the impacts'."""

from __future__ import annotations

import pytest

from lfo_msgs_py.values import GameEvent, GameEventKind
from lfo_primitives_ros.hockey.table import PhysicsNoise, load_table
from lfo_sim_bridge.hockey.cell import CellParams, SimulatedHockeyCell, hand_aside
from lfo_sim_bridge.hockey.physics import RIM, Contact
from lfo_sim_bridge.hockey.rules import RulesParams
from lfo_sim_bridge.hockey.tally import EndCrossing, first_shot_settled, tally_robot
from support.ros_graph import REPO_ROOT

TABLE = load_table(REPO_ROOT / 'config' / 'hockey' / 'table.yaml')
END_X = TABLE.length / 2 - TABLE.puck_radius


def contact(kind: str, time_s: float, x: float, y: float, normal: tuple[float, float],
            out: tuple[float, float]) -> Contact:
    return Contact(kind=kind, time_s=time_s, x=x, y=y, normal=normal, velocity_in=(0.0, 0.0), velocity_out=out)


SHOT = contact('robot_paddle', 1.0, -0.65, -0.1, (1.0, 0.0), (1.6, 0.1))
SIDE = contact('rim', 1.5, 0.2, TABLE.width / 2 - TABLE.puck_radius, (0.0, -1.0), (1.5, -0.1))
END = contact('rim', 2.0, END_X, 0.2, (-1.0, 0.0), (-1.2, -0.1))


def test_a_shot_is_settled_by_the_person_s_end_rim_not_by_a_side_rim() -> None:
    assert not first_shot_settled(TABLE, [], [])
    assert not first_shot_settled(TABLE, [SHOT], [])
    assert not first_shot_settled(TABLE, [SHOT, SIDE], [])
    assert first_shot_settled(TABLE, [SHOT, SIDE, END], [])
    (shot,) = tally_robot(TABLE, [SHOT, SIDE, END], [], kind_at=lambda _: ('bank_shot', 0.0)).shots
    assert shot.outcome == 'wide' and shot.crossed_y == 0.2


def test_a_shot_is_settled_by_a_goal_or_another_touch_of_the_robot_s_paddle() -> None:
    goal = GameEvent(stamp_ns=2 * 10**9, game=1, kind=GameEventKind.GOAL, x=TABLE.length / 2 + 0.01, y=0.03, detail='')
    assert first_shot_settled(TABLE, [SHOT, SIDE], [goal])
    again = contact('robot_paddle', 1.2, -0.5, -0.1, (1.0, 0.0), (1.0, 0.0))
    assert first_shot_settled(TABLE, [SHOT, again], [])
    assert tally_robot(TABLE, [SHOT, again], [], kind_at=lambda _: ('straight_shot', 0.0)).shots[0].outcome == 'short'


def test_a_touch_too_slow_to_be_a_shot_is_not_the_shot() -> None:
    nudge = contact('robot_paddle', 0.5, -0.65, -0.1, (1.0, 0.0), (0.1, 0.0))
    assert not first_shot_settled(TABLE, [nudge, SIDE], [])
    assert first_shot_settled(TABLE, [nudge, SHOT, END], [])


def sent(x: float, y: float, vx: float, vy: float) -> tuple[list[float], list, list]:
    """The puck put down and sent off on the quiet table: EndCrossing's answers from every frame, contacts, events."""
    params = CellParams(rules=RulesParams(serves=False), person_plays=False, person_hand=hand_aside(TABLE),
                        noise=PhysicsNoise(), keep_contacts=True)
    cell = SimulatedHockeyCell(TABLE, None, None, camera=None, params=params)
    events = cell.put_puck(x, y)
    cell.physics.place_puck(x, y, vx, vy)
    crossing, found = EndCrossing(TABLE), []
    for _ in range(1000):  # 2 s
        happened, snapshot = cell.step()
        events += happened
        if snapshot is not None and snapshot.puck is not None:
            p = snapshot.puck
            answer = crossing.update(p.x, p.y, p.vx, p.vy)
            found += [answer] if answer is not None else []
    return found, cell.record.contacts, events


@pytest.mark.parametrize(('start', 'velocity'), [((0.2, 0.25), (2.0, 0.1)), ((-0.6, -0.1), (1.2, -0.9))],
                         ids=['straight, wide of the goal', 'off the side rim, then wide'])
def test_a_puck_meeting_the_end_rim_crosses_where_its_rim_contact_is(start, velocity) -> None:
    found, contacts, _ = sent(*start, *velocity)
    end = [c for c in contacts if c.kind == RIM and c.normal[0] < -0.5]
    assert len(end) == 1 and len(found) == 1, (found, contacts)
    assert found[0] == pytest.approx(end[0].y, abs=0.002)
    assert len([c for c in contacts if c.kind == RIM]) == (2 if start[0] < 0 else 1)  # the side rim gave none


def test_a_puck_into_the_goal_has_no_rim_crossing_its_goal_event_is_the_crossing() -> None:
    found, contacts, events = sent(0.2, 0.0, 2.0, 0.03)
    goals = [e for e in events if e.kind is GameEventKind.GOAL]
    assert found == [] and contacts == [] and len(goals) == 1 and goals[0].x > 0 and abs(goals[0].y) < 0.05
