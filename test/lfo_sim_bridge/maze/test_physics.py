"""The marble's physics: rolling acceleration, rolling resistance, inelastic walls, corners, holes."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from lfo_primitives_ros.maze.layout import Hole, Layout, ReferencePath, Wall, load_layout
from lfo_sim_bridge.maze.physics import GRAVITY, MarbleParams, MarblePhysics
from support.ros_graph import REPO_ROOT

FRICTIONLESS = MarbleParams(rolling_resistance=0.0, static_resistance=0.0)
OPEN = Layout(
    name='open', source=None, width=1.0, height=1.0, marble_radius=0.0064,
    walls=(Wall(-0.5, -0.5, 0.5, -0.49), Wall(-0.5, 0.49, 0.5, 0.5), Wall(-0.5, -0.5, -0.49, 0.5), Wall(0.49, -0.5, 0.5, 0.5)),
    holes=(Hole(0.3, 0.3, 0.0075),), markers=((0, 0),) * 4, start=(0.0, 0.0), goal=Hole(-0.3, -0.3, 0.01),
    path=ReferencePath([(0.0, 0.0), (-0.3, -0.3)]), demonstrations=(),
)


def _roll(physics: MarblePhysics, tilt: tuple[float, float], seconds: float) -> Hole | None:
    steps = round(seconds / physics.params.step_s)
    fell = None
    for _ in range(steps // 5):
        fell = physics.advance(tilt, tilt, 5) or fell
    return fell


@pytest.mark.parametrize(('tilt', 'axis', 'sign'), [((0.0, 0.02), 0, 1), ((0.02, 0.0), 1, -1), ((0.0, -0.035), 0, -1)])
def test_a_free_roll_accelerates_at_five_sevenths_g_sin_tilt(tilt, axis: int, sign: int) -> None:
    physics = MarblePhysics(OPEN, FRICTIONLESS)
    _roll(physics, tilt, 1.0)
    expected = 5 / 7 * GRAVITY * math.sin(max(tilt, key=abs))
    distance = (physics.x, physics.y)[axis]
    speed = (physics.vx, physics.vy)[axis]
    assert speed == pytest.approx(sign * abs(expected) * 1.0, rel=0.02)
    assert distance == pytest.approx(sign * abs(expected) * 0.5, rel=0.02)


def test_rolling_resistance_slows_a_free_roll_by_its_coefficient() -> None:
    params = MarbleParams(rolling_resistance=0.004, static_resistance=0.004)
    physics = MarblePhysics(OPEN, params)
    _roll(physics, (0.0, 0.02), 1.0)
    assert physics.vx == pytest.approx(5 / 7 * GRAVITY * math.sin(0.02) - 0.004 * GRAVITY, rel=0.02)


def test_a_marble_at_rest_stays_put_below_the_stiction_tilt() -> None:
    physics = MarblePhysics(OPEN, MarbleParams(static_resistance=0.006))
    _roll(physics, (0.0, 0.005), 1.0)  # 5/7 sin(0.005) = 0.0036 < 0.006
    assert (physics.x, physics.y, physics.vx) == (0.0, 0.0, 0.0)


@pytest.mark.parametrize('restitution', [0.1, 0.3, 0.4])
def test_a_wall_impact_keeps_restitution_squared_of_the_energy(restitution: float) -> None:
    physics = MarblePhysics(OPEN, dataclasses.replace(FRICTIONLESS, restitution=restitution))
    physics.place(0.4, 0.0, 0.3, 0.0)
    _roll(physics, (0.0, 0.0), 0.5)
    assert physics.vx < 0
    assert (physics.vx / 0.3) ** 2 == pytest.approx(restitution**2, rel=0.02)


def test_a_marble_pressed_into_a_corner_rests_there() -> None:
    physics = MarblePhysics(OPEN, MarbleParams())
    assert _roll(physics, (0.03, 0.03), 6.0) is None  # towards +x, -y
    r = OPEN.marble_radius
    assert (physics.x, physics.y) == pytest.approx((0.49 - r, -0.49 + r), abs=1e-4)
    assert math.hypot(physics.vx, physics.vy) < 1e-3


def test_a_marble_whose_centre_passes_over_a_hole_falls() -> None:
    physics = MarblePhysics(OPEN, FRICTIONLESS)
    physics.place(0.2, 0.3, 0.2, 0.0)
    assert _roll(physics, (0.0, 0.0), 1.0) == OPEN.holes[0]
    physics.place(0.2, 0.3 + 0.0076, 0.2, 0.0)  # its centre passes just outside the hole
    assert _roll(physics, (0.0, 0.0), 1.0) is None


def test_the_marble_never_leaves_the_shipped_board_under_random_tilts() -> None:
    layout = load_layout(REPO_ROOT / 'config' / 'maze' / 'layouts' / 'serpentine.yaml')
    physics = MarblePhysics(layout, MarbleParams(acceleration_noise=0.05), np.random.default_rng(3))
    rng = np.random.default_rng(4)
    for _ in range(3000):
        tilt = tuple(rng.uniform(-0.06, 0.06, 2))
        if physics.advance(tilt, tilt, 5):
            physics.place(*layout.start)
        assert layout.clearance(physics.x, physics.y) >= layout.marble_radius - 1e-6


def test_runs_are_deterministic_for_a_seed() -> None:
    def run(seed: int) -> tuple[float, float]:
        physics = MarblePhysics(OPEN, MarbleParams(acceleration_noise=0.02), np.random.default_rng(seed))
        _roll(physics, (0.01, 0.01), 1.0)
        return physics.x, physics.y

    assert run(1) == run(1) != run(2)
