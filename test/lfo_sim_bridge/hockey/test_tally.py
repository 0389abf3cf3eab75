"""A shot's tally from the simulator's impacts: when what follows a shot settles it, and how it is counted."""

from __future__ import annotations

from pathlib import Path

from lfo_msgs_py.values import GameEvent, GameEventKind
from lfo_primitives_ros.hockey.table import load_table
from lfo_sim_bridge.hockey.physics import Contact
from lfo_sim_bridge.hockey.tally import first_shot_settled, tally_robot

TABLE = load_table(Path(__file__).resolve().parents[3] / 'config' / 'hockey' / 'table.yaml')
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
