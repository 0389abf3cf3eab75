"""The robot's shots from ground truth: the live graph's measure of a crossing, from frames, against the impacts'."""

from __future__ import annotations

import pytest

from lfo_msgs_py.values import GameEventKind
from lfo_primitives_ros.hockey.table import PhysicsNoise, load_table
from lfo_sim_bridge.hockey.cell import CellParams, SimulatedHockeyCell, hand_aside
from lfo_sim_bridge.hockey.physics import RIM
from lfo_sim_bridge.hockey.rules import RulesParams
from lfo_sim_bridge.hockey.tally import EndCrossing
from support.ros_graph import REPO_ROOT

TABLE = load_table(REPO_ROOT / 'config' / 'hockey' / 'table.yaml')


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
