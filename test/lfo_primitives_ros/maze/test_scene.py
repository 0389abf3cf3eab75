"""The maze drawn for a person: every part of the layout where it is, in metres, and the agent's intent by kind."""

from __future__ import annotations

import math

import pytest

from lfo_msgs_py.shapes import Shape, ShapeKind
from lfo_msgs_py.values import ActivePrimitive, ObjectState
from lfo_primitives_ros.maze.layout import load_layout
from lfo_primitives_ros.maze.scene import KIND_COLOURS, TILT_ARROW_S2, VELOCITY_ARROW_S, WALL_HEIGHT_M, MazeScene
from lfo_primitives_ros.maze.task import KINDS, SUB_GOAL_KEYS, acceleration_of
from support.ros_graph import REPO_ROOT

LAYOUT = load_layout(REPO_ROOT / 'config' / 'maze' / 'layouts' / 'serpentine.yaml')
SCENE = MazeScene(LAYOUT)
SUB_GOALS = {
    'leave_corner': {'bx': 0.01, 'by': -0.02, 'vx': 0.02, 'vy': -0.01},
    'roll_to_corner': {'x': 0.1254, 'y': 0.1029, 'bx': -0.01, 'by': 0.02},
    'roll_off_wall': {'x': 0.07, 'y': 0.0284, 'vx': -0.04, 'vy': 0.0, 'bx': 0.0, 'by': -0.02},
    'roll_from_wall': {'x': 0.03, 'y': -0.1029, 'vx': 0.03, 'vy': 0.02, 'bx': 0.01, 'by': 0.01},
    'guide': {'x': -0.085, 'y': -0.045, 'vx': -0.01, 'vy': -0.03, 'via_x': -0.08, 'via_y': -0.035},
}
STATE = (-0.1254, 0.1029, 0.0, 0.0, 0.0, 0.0)


def _group(shapes: tuple[Shape, ...], group: str, kind: ShapeKind | None = None) -> list[Shape]:
    return [s for s in shapes if s.group == group and (kind is None or s.kind is kind)]


def test_every_wall_is_a_block_on_its_footprint_and_the_board_is_its_size() -> None:
    shapes = SCENE.static_shapes()
    walls = _group(shapes, 'walls', ShapeKind.BOX)
    assert len(walls) == len(LAYOUT.walls) == 6
    for wall, block in zip(LAYOUT.walls, walls, strict=True):
        (x, y, z), (dx, dy, dz) = block.position, block.size
        assert (x - dx / 2, y - dy / 2, x + dx / 2, y + dy / 2) == pytest.approx(
            (wall.x_min, wall.y_min, wall.x_max, wall.y_max), abs=1e-12)
        assert (z - dz / 2, dz) == pytest.approx((0.0, WALL_HEIGHT_M))  # standing on the surface, z up
    [board] = _group(shapes, 'board')
    assert board.size[:2] == (0.276, 0.231) and board.position[:2] == (0.0, 0.0)
    assert board.position[2] + board.size[2] / 2 == pytest.approx(0.0)  # its top is the playing surface


def test_every_hole_the_goal_start_and_path_are_where_the_layout_puts_them() -> None:
    shapes = SCENE.static_shapes()
    holes = _group(shapes, 'holes', ShapeKind.CYLINDER)
    assert [(h.position[:2], h.size[0]) for h in holes] == [((h.x, h.y), 2 * h.radius) for h in LAYOUT.holes]
    assert len(holes) == 12 and all(h.size[0] == 0.015 for h in holes)  # 7.5 mm radius: metres, not pixels
    [goal] = _group(shapes, 'goal', ShapeKind.CYLINDER)
    assert goal.position[:2] == (0.108, -0.075) and goal.size[0] == pytest.approx(0.020)
    [start] = _group(shapes, 'start')
    assert start.position[:2] == LAYOUT.start
    [path] = _group(shapes, 'path', ShapeKind.LINE_STRIP)
    assert [p[:2] for p in path.points] == list(LAYOUT.path.points)
    assert all(s.position[2] >= 0.0 for s in (*holes, goal, start)), 'flat parts lie on the surface, not under it'


def test_the_marble_is_drawn_resting_on_the_board_with_its_velocity() -> None:
    state = ObjectState(stamp_ns=1, frame_id='board', object_name='marble', x=0.05, y=-0.02, vx=0.03, vy=0.0)
    ball, velocity = SCENE.object_shapes(state)
    assert (ball.kind, ball.group, ball.position, ball.size[0]) == (ShapeKind.SPHERE, 'marble', (0.05, -0.02, 0.0064), 0.0128)
    assert velocity.kind is ShapeKind.ARROW
    assert velocity.points[1][0] - velocity.points[0][0] == pytest.approx(0.03 * VELOCITY_ARROW_S)
    resting = ObjectState(stamp_ns=1, frame_id='board', object_name='marble', x=0.05, y=-0.02, vx=0.0, vy=0.0)
    assert [s.kind for s in SCENE.object_shapes(resting)] == [ShapeKind.SPHERE]  # no arrow of no length


def _decision(kind: str, sub_goal: dict[str, float], state: tuple[float, ...] = STATE) -> ActivePrimitive:
    return ActivePrimitive(stamp_ns=1, sequence=7, kind=kind, sub_goal=sub_goal, state=state)


@pytest.mark.parametrize('kind', KINDS)
def test_each_kind_draws_its_sub_goal_from_its_own_keys(kind: str) -> None:
    goal = SUB_GOALS[kind]
    shapes = SCENE.decision_shapes(_decision(kind, goal))
    assert {s.group for s in shapes} == {'primitive'}
    [label] = _group(shapes, 'primitive', ShapeKind.TEXT)
    assert label.text == f'{kind} #7'
    keys = SUB_GOAL_KEYS[kind]
    targets = _group(shapes, 'primitive', ShapeKind.CYLINDER)
    lines = _group(shapes, 'primitive', ShapeKind.LINE_STRIP)
    arrows = {s.rgba: s for s in _group(shapes, 'primitive', ShapeKind.ARROW)}
    anchor = (goal['x'], goal['y']) if 'x' in keys else STATE[:2]
    if 'x' in keys:
        assert [t.position[:2] for t in targets] == [anchor] and targets[0].rgba == KIND_COLOURS[kind]
        [line] = lines  # from where the marble was decided at to the sub-goal's position
        assert line.points[0][:2] == STATE[:2] and line.points[-1][:2] == anchor
    else:
        assert targets == [] and lines == []
    assert label.position[:2] == anchor
    expected = []
    if 'vx' in keys:
        expected.append((goal['vx'] * VELOCITY_ARROW_S, goal['vy'] * VELOCITY_ARROW_S))
    if 'bx' in keys:
        ax, ay = acceleration_of(goal['bx'], goal['by'])
        expected.append((ax * TILT_ARROW_S2, ay * TILT_ARROW_S2))
    drawn = [(a.points[1][0] - a.points[0][0], a.points[1][1] - a.points[0][1]) for a in arrows.values()]
    assert len(drawn) == len(expected)
    assert [c for v in drawn for c in v] == pytest.approx([c for v in expected for c in v])
    assert all(a.points[0][:2] == anchor for a in arrows.values())


def test_a_guide_goes_through_its_halfway_point() -> None:
    [line] = _group(SCENE.decision_shapes(_decision('guide', SUB_GOALS['guide'])), 'primitive', ShapeKind.LINE_STRIP)
    assert [p[:2] for p in line.points] == [STATE[:2], (-0.08, -0.035), (-0.085, -0.045)]
    without_via = {k: v for k, v in SUB_GOALS['guide'].items() if not k.startswith('via')}
    [line] = _group(SCENE.decision_shapes(_decision('guide', without_via)), 'primitive', ShapeKind.LINE_STRIP)
    assert len(line.points) == 2


def test_every_kind_has_a_colour_of_its_own() -> None:
    assert set(KIND_COLOURS) == set(KINDS) and len(set(KIND_COLOURS.values())) == len(KINDS)


@pytest.mark.parametrize(
    ('decision', 'words'),
    [
        (_decision('bank_shot', {'x': 0.0, 'y': 0.0}), 'bank_shot #7: not a maze primitive'),
        (_decision('roll_to_corner', {'x': 0.1}), 'roll_to_corner #7: sub-goal incomplete'),
        (_decision('guide', {**SUB_GOALS['guide'], 'vx': math.nan}), 'guide #7: sub-goal incomplete'),
        (_decision('leave_corner', SUB_GOALS['leave_corner'], state=()), 'leave_corner #7'),
    ],
)
def test_what_cannot_be_drawn_is_named_not_guessed(decision: ActivePrimitive, words: str) -> None:
    shapes = SCENE.decision_shapes(decision)
    labels = _group(shapes, 'primitive', ShapeKind.TEXT)
    assert [label.text for label in labels] == [words]
    if 'leave_corner' not in words:
        assert shapes == tuple(labels)


def test_an_idle_decision_draws_nothing() -> None:
    assert SCENE.decision_shapes(ActivePrimitive(stamp_ns=1, sequence=8, kind='')) == ()
