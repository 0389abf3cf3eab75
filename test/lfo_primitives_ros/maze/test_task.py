"""The maze's sight across its board: which data points a state may select from (none across a wall, none whose way
from the marble passes over a hole)."""

from __future__ import annotations

import numpy as np

from lfo_primitives_ros.maze.layout import load_layout
from lfo_primitives_ros.maze.task import BoardSight
from support.primitives import LAYOUT

SIGHT = BoardSight(LAYOUT)
ON_TOP_WALL = 0.1095 - LAYOUT.marble_radius  # a marble's centre pressed on the top wall


def _usable(start: tuple[float, float], *ends: tuple[float, float]) -> list[bool]:
    states = np.array([(x, y, 0.0, 0.0, 0.0, 0.0) for x, y in ends])
    return SIGHT(np.array((*start, 0.1, -0.1, 0.01, 0.0)), states, [{}] * len(states)).tolist()


def test_a_point_across_a_wall_is_not_usable_however_near_and_one_in_the_lane_is() -> None:
    # The top lane above the upper inner wall (y 0.035-0.040): 3 cm below, across it, is the middle lane.
    assert _usable((0.0, 0.05), (0.0, 0.02), (0.1, 0.06), (-0.12, 0.1)) == [False, True, True]
    # Through the gap at the wall's right end (x 0.070-0.132) the marble rolls straight down; past the end's
    # corner it does not: a marble's centre cannot come within its radius of the wall.
    assert _usable((0.1256, 0.06), (0.1256, 0.0), (0.0775, 0.0)) == [True, True]
    assert _usable((0.06, 0.05), (0.09, 0.02), (0.05, 0.0)) == [False, False]


def test_a_marble_pressed_on_a_wall_sees_the_points_along_it_despite_vision_noise() -> None:
    assert _usable((-0.1, ON_TOP_WALL + 0.0004), (0.1, ON_TOP_WALL), (0.1, ON_TOP_WALL + 0.0004), (-0.1, ON_TOP_WALL)) \
        == [True, True, True]


def _walked(start: tuple[float, float], ends: np.ndarray, grow: float) -> list[bool]:
    """Whether each segment from ``start`` stays out of every grown wall, at 400 points along it."""
    walls = np.array([(w.x_min, w.y_min, w.x_max, w.y_max) for w in LAYOUT.walls])
    along = np.array(start) + np.linspace(0.0, 1.0, 400)[None, :, None] * (ends[:, None, :2] - np.array(start))  # E x T x 2
    x, y = along[..., 0, None], along[..., 1, None]
    inside = (walls[:, 0] - grow < x) & (x < walls[:, 2] + grow) & (walls[:, 1] - grow < y) & (y < walls[:, 3] + grow)
    return (~inside.any(axis=(1, 2))).tolist()


def test_the_vectorised_test_agrees_with_walking_each_segment() -> None:
    rng = np.random.default_rng(3)
    inside = []
    while len(inside) < 300:  # marble positions on the board clear of every wall (holes do not block sight)
        x, y = rng.uniform(-0.13, 0.13), rng.uniform(-0.108, 0.108)
        if LAYOUT.clearance(x, y) >= LAYOUT.marble_radius:
            inside.append((x, y))
    starts, ends = inside[:100], np.array([(x, y, 0.0, 0.0, 0.0, 0.0) for x, y in inside[100:]])
    blocked = 0
    for start in starts:
        walked = _walked(start, ends, LAYOUT.marble_radius - 0.001)
        seen = SIGHT(np.array((*start, 0.0, 0.0, 0.0, 0.0)), ends, [{}] * len(ends)).tolist()
        disagree = [i for i, (a, b) in enumerate(zip(walked, seen, strict=True)) if a != b]
        assert len(disagree) <= 1, (start, disagree)  # a segment grazing a corner between two walking steps
        blocked += seen.count(False)
    assert 0.3 < blocked / (100 * 200) < 0.9  # both answers are common on a board of three lanes


NARROW = '''
schema: lfo_maze_layout
version: 1
name: narrow_test
board: {width: 0.276, height: 0.231}
marble_radius: 0.0064
walls:
  - [-0.138, 0.1095, 0.138, 0.1155]
  - [-0.138, -0.1155, 0.138, -0.1095]
  - [-0.138, -0.1155, -0.132, 0.1155]
  - [0.132, -0.1155, 0.138, 0.1155]
  - [-0.132, 0.0575, 0.080, 0.0625]   # 5 mm walls, 5 cm lanes between them
  - [-0.080, 0.0025, 0.132, 0.0075]
holes: [[0.0, -0.06, 0.0075]]
markers: [[-0.135, 0.1125], [0.135, 0.1125], [0.135, -0.1125], [-0.135, -0.1125]]
start: [-0.1254, 0.1029]
goal: [0.108, -0.08, 0.010]
path: [[-0.1254, 0.1029], [0.1254, 0.1029], [0.1254, 0.035], [-0.1254, 0.035], [-0.1254, -0.08], [0.108, -0.08]]
'''


def test_on_narrow_lanes_the_corner_across_a_five_millimetre_wall_is_not_usable(tmp_path) -> None:
    path = tmp_path / 'narrow.yaml'
    path.write_text(NARROW)
    sight = BoardSight(load_layout(path))
    # The marble in the middle lane's top left corner; 1.8 cm above it, across the 5 mm wall, the top lane's corner,
    # and under the lower wall the bottom lane; along its own lane, and down through the gap at its left end, it rolls.
    corner = (-0.1256, 0.0511, 0.0, 0.0, 0.0, 0.0)
    states = np.array([(-0.1256, 0.0689, 0.0, 0.0, 0.0, 0.0), (-0.07, -0.0039, 0.0, 0.0, 0.0, 0.0),
                       (0.05, 0.0511, 0.0, 0.0, 0.0, 0.0), (-0.1256, -0.03, 0.0, 0.0, 0.0, 0.0)])
    assert sight(np.array(corner), states, [{}] * len(states)).tolist() == [False, False, True, True]


def test_a_point_whose_way_from_the_marble_passes_over_a_hole_is_not_usable(tmp_path) -> None:
    path = tmp_path / 'narrow.yaml'
    path.write_text(NARROW)
    sight = BoardSight(load_layout(path))
    # The marble at the bottom lane's left end, level with its hole (x 0, y -0.06, radius 7.5 mm); every point
    # starts beside it, in sight. Its corner straight across the hole is no place to roll to; the bottom-right
    # corner, whose way passes 21 mm below the hole, is; so is a guide bending 3 cm below the hole to the same
    # place, and leaving a corner 12 cm short of the hole.
    marble = np.array((-0.1254, -0.06, 0.0, 0.0, 0.0, 0.0))
    states = np.array([(-0.12, -0.06, 0.0, 0.0, 0.0, 0.0)] * 5)
    sub_goals = [{'x': 0.1254, 'y': -0.06, 'bx': 0.0, 'by': 0.01},
                 {'x': 0.1254, 'y': -0.1029, 'bx': 0.0, 'by': 0.01},
                 {'x': 0.1254, 'y': -0.06, 'vx': 0.03, 'vy': 0.0, 'via_x': 0.0, 'via_y': -0.09},
                 {'x': 0.1254, 'y': -0.06, 'vx': 0.03, 'vy': 0.0},
                 {'bx': 0.01, 'by': 0.0, 'vx': 0.03, 'vy': 0.0}]
    assert sight(marble, states, sub_goals).tolist() == [False, True, True, False, True]
    # The way is judged from the marble, not from where the point started: from beyond the hole, the same corner is.
    beyond = np.array((0.05, -0.06, 0.0, 0.0, 0.0, 0.0))
    assert sight(beyond, np.array([(0.06, -0.06, 0.0, 0.0, 0.0, 0.0)]), sub_goals[:1]).tolist() == [True]


def test_leaving_a_corner_towards_a_hole_a_few_millimetres_on_is_not_usable(tmp_path) -> None:
    """Its sub-goal is a tilt and an exit velocity: its way is the 8 mm along that velocity after which it has left."""
    path = tmp_path / 'narrow.yaml'
    path.write_text(NARROW)
    sight = BoardSight(load_layout(path))
    marble = np.array((-0.0125, -0.06, 0.0, 0.0, 0.0, 0.0))  # 12.5 mm left of the hole's centre, 5 mm from its edge
    states = np.array([(-0.013, -0.06, 0.0, 0.0, 0.0, 0.0)] * 4)
    leave = [{'bx': 0.01, 'by': 0.0, 'vx': 0.03, 'vy': 0.0},     # on towards the hole: over it within 8 mm
             {'bx': -0.01, 'by': 0.0, 'vx': -0.03, 'vy': 0.0},   # back away from it
             {'bx': 0.0, 'by': 0.01, 'vx': 0.0, 'vy': 0.03},     # up, past its edge 12.5 mm from its centre
             {'bx': 0.0, 'by': 0.0, 'vx': 0.0, 'vy': 0.0}]       # no way to judge: its start alone
    assert sight(marble, states, leave).tolist() == [False, True, True, True]

