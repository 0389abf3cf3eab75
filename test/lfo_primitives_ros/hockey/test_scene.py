"""The hockey table drawn for a person: table, rims, goals, puck and paddles where they are, and the agent's intent by kind."""

from __future__ import annotations

import pytest

from lfo_msgs_py.shapes import Shape, ShapeKind
from lfo_msgs_py.values import ActivePrimitive, ObjectState
from lfo_primitives_ros.hockey.scene import KIND_COLOURS, VELOCITY_ARROW_S, HockeyScene
from lfo_primitives_ros.hockey.table import load_table
from lfo_primitives_ros.hockey.task import KINDS
from support.ros_graph import REPO_ROOT

TABLE = load_table(REPO_ROOT / 'config' / 'hockey' / 'table.yaml')
SCENE = HockeyScene(TABLE)
STATE = (-0.4, 0.1, -1.0, 0.2, -0.8, 0.0)
SUB_GOALS = {
    'straight_shot': {'target_y': 0.05, 'speed': 2.5},
    'bank_shot': {'target_y': -0.03, 'rim_x': 0.2, 'rim_y': 0.495, 'speed': 3.0},
    'defend_goal': {'x': -0.8, 'y': 0.05},
    'slow_puck': {'vx': 1.5, 'vy': -0.2},
    'idle': {'x': -0.85, 'y': 0.0},
}


def _group(shapes: tuple[Shape, ...], group: str, kind: ShapeKind | None = None) -> list[Shape]:
    return [s for s in shapes if s.group == group and (kind is None or s.kind is kind)]


def _decision(kind: str, sub_goal: dict[str, float] | None = None) -> ActivePrimitive:
    return ActivePrimitive(stamp_ns=1, sequence=7, kind=kind, sub_goal=SUB_GOALS.get(kind, {}) if sub_goal is None else sub_goal,
                           state=STATE)


def test_the_surface_is_the_tables_size_and_the_rims_leave_each_goal_opening_free() -> None:
    shapes = SCENE.static_shapes()
    [surface] = _group(shapes, 'surface', ShapeKind.BOX)
    assert surface.size[:2] == (TABLE.length, TABLE.width) and surface.position[:2] == (0.0, 0.0)
    assert surface.position[2] + surface.size[2] / 2 == pytest.approx(0.0)  # its top is the playing surface
    rims = _group(shapes, 'rims', ShapeKind.BOX)
    assert len(rims) == 6  # two side rims, and each end rim in two pieces
    ends = [r for r in rims if abs(r.position[0]) > TABLE.length / 2]
    for rim in ends:  # the pieces stop at the opening's edges and at the side rims'
        inner = abs(rim.position[1]) - rim.size[1] / 2
        outer = abs(rim.position[1]) + rim.size[1] / 2
        assert (inner, outer) == pytest.approx((TABLE.goal_width / 2, TABLE.width / 2))
    sides = [r for r in rims if abs(r.position[0]) < 1e-9]
    assert sorted(abs(r.position[1]) - r.size[1] / 2 for r in sides) == pytest.approx([TABLE.width / 2] * 2)
    goals = _group(shapes, 'goals')
    assert sorted((g.position[0] > 0, g.size[1]) for g in goals) == [(False, TABLE.goal_width), (True, TABLE.goal_width)]
    assert all(abs(g.position[0]) > TABLE.length / 2 for g in goals)  # behind the goal lines


def test_the_puck_and_the_paddles_are_drawn_their_size_where_seen_with_their_velocity() -> None:
    puck = SCENE.object_shapes(ObjectState(stamp_ns=1, frame_id='table', object_name='puck', x=0.3, y=-0.2, vx=2.0, vy=0.0))
    body, velocity = puck
    assert body.kind is ShapeKind.CYLINDER and body.size[0] == pytest.approx(2 * TABLE.puck_radius)
    assert body.position[:2] == (0.3, -0.2) and body.position[2] == pytest.approx(TABLE.puck_height / 2)
    assert velocity.kind is ShapeKind.ARROW
    assert velocity.points[1][0] - velocity.points[0][0] == pytest.approx(2.0 * VELOCITY_ARROW_S)
    [paddle] = SCENE.object_shapes(ObjectState(stamp_ns=1, frame_id='table', object_name='robot_paddle', x=-0.8, y=0.0,
                                               vx=0.0, vy=0.0))
    assert paddle.size[0] == pytest.approx(2 * TABLE.mallet_radius) and paddle.group == 'robot_paddle'


def test_a_shots_target_is_on_the_persons_goal_line_reached_through_the_rim_for_a_bank_shot() -> None:
    straight = SCENE.decision_shapes(_decision('straight_shot'))
    [target] = _group(straight, 'primitive', ShapeKind.CYLINDER)
    assert target.position[:2] == (TABLE.length / 2, 0.05) and target.rgba == KIND_COLOURS['straight_shot']
    [way] = _group(straight, 'primitive', ShapeKind.LINE_STRIP)
    assert [p[:2] for p in way.points] == [STATE[:2], (TABLE.length / 2, 0.05)]
    [label] = _group(straight, 'primitive', ShapeKind.TEXT)
    assert label.text == 'straight_shot #7 2.5 m/s'
    bank = SCENE.decision_shapes(_decision('bank_shot'))
    [way] = _group(bank, 'primitive', ShapeKind.LINE_STRIP)
    assert [p[:2] for p in way.points] == [STATE[:2], (0.2, 0.495), (TABLE.length / 2, -0.03)]


def test_defend_idle_and_slow_puck_draw_the_paddles_place_or_the_pucks_wanted_velocity() -> None:
    defend = SCENE.decision_shapes(_decision('defend_goal'))
    [block] = _group(defend, 'primitive', ShapeKind.CYLINDER)
    assert block.position[:2] == (-0.8, 0.05)
    [rest] = _group(SCENE.decision_shapes(_decision('idle')), 'primitive', ShapeKind.CYLINDER)
    assert rest.position[:2] == (-0.85, 0.0)
    slow = SCENE.decision_shapes(_decision('slow_puck'))
    [push] = _group(slow, 'primitive', ShapeKind.ARROW)
    assert push.points[0][:2] == STATE[:2]
    assert (push.points[1][0] - push.points[0][0], push.points[1][1] - push.points[0][1]) == \
        pytest.approx((1.5 * VELOCITY_ARROW_S, -0.2 * VELOCITY_ARROW_S))
    assert set(SUB_GOALS) == set(KINDS)  # every kind is drawn by these tests


def test_an_unknown_kind_or_an_incomplete_sub_goal_is_named_not_drawn_and_no_decision_draws_nothing() -> None:
    [unknown] = SCENE.decision_shapes(_decision('roll_off_wall', {}))
    assert unknown.kind is ShapeKind.TEXT and 'not a hockey primitive' in unknown.text
    [partial] = SCENE.decision_shapes(_decision('bank_shot', {'target_y': 0.0}))
    assert 'sub-goal incomplete' in partial.text
    assert SCENE.decision_shapes(_decision('', {})) == ()
