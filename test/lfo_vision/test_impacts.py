"""A marble driven into the walls: the tracker's estimates right after each impact against those on straight runs."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from lfo_sim_bridge.maze.physics import MarbleParams, MarblePhysics
from lfo_sim_bridge.maze.render import MazeRenderer, RenderParams
from lfo_vision.kalman import ConstantVelocityFilter
from lfo_vision.lens import Lens
from lfo_vision.tracker import BlobTracker

from .conftest import CAMERA, LAYOUT, shipped_tracker_params

# The board's outer frame only: 25 cm lanes, so that the marble reaches 0.2-0.5 m/s before each wall.
BOX = dataclasses.replace(LAYOUT, walls=tuple(w for w in LAYOUT.walls if min(w.x_max - w.x_min, w.y_max - w.y_min) < 0.02
                                              and max(w.x_max - w.x_min, w.y_max - w.y_min) > 0.2), holes=())
TILTS = ((0.0, 0.05), (0.05, 0.0), (0.0, -0.05), (-0.05, 0.0), (0.03, 0.04), (-0.04, -0.03))
"""Aimed at for 0.75 s each: the marble runs into a wall, bounces, and runs into the next."""
TILT_STEP = 0.5 / 60
"""Per frame, at the maze driver's max_rate (0.5 rad/s)."""
FRAMES = 720


@dataclasses.dataclass(frozen=True)
class Errors:
    straight: list[tuple[float, float]]
    """(position m, velocity m/s) on frames 10 or more from any impact."""
    after: list[list[tuple[float, float]]]
    """Per impact, the frames from the first after it on."""


def _errors(restitution: float, **tracker: float) -> Errors:
    """The tracker's errors on the shaded marble, rendered as the simulator does, against the physics' truth."""
    physics = MarblePhysics(BOX, MarbleParams(restitution=restitution))
    physics.place(0.0, 0.0)
    renderer = MazeRenderer(BOX, CAMERA, RenderParams(), np.random.default_rng(0))
    # The mapping made from every image: a tilting board's mapping refreshed at 20 Hz is up to a
    # millimetre stale on straight runs and at impacts alike, which is not what this is about.
    blob_tracker = BlobTracker(shipped_tracker_params(calibration_period_s=0.0, **tracker), Lens(CAMERA.matrix))
    truth, errors = [], []
    tilt = (0.0, 0.0)
    for i in range(FRAMES):
        before, target = tilt, TILTS[(i // 45) % len(TILTS)]
        tilt = (before[0] + max(-TILT_STEP, min(TILT_STEP, target[0] - before[0])),
                before[1] + max(-TILT_STEP, min(TILT_STEP, target[1] - before[1])))
        physics.advance(before, tilt, 20)
        state = physics.state
        [estimate] = blob_tracker.process(renderer.render(tilt, (state.x, state.y)), round((i + 1) * 1e9 / 60)).states
        truth.append(state)
        errors.append((math.hypot(estimate.x - state.x, estimate.y - state.y),
                       math.hypot(estimate.vx - state.vx, estimate.vy - state.vy)))
    impacts = [i for i in range(1, FRAMES) if math.hypot(truth[i].vx - truth[i - 1].vx, truth[i].vy - truth[i - 1].vy) > 0.05]
    near = {j for i in impacts for j in range(i - 1, i + 10)}
    return Errors(straight=[e for j, e in enumerate(errors) if j >= 30 and j not in near],
                  after=[errors[i:i + 3] for i in impacts if i + 3 <= FRAMES])


@pytest.mark.parametrize('restitution', [0.3, 0.6])
def test_after_an_impact_the_estimate_is_as_good_as_on_a_straight_run_and_the_velocity_restarts(restitution) -> None:
    errors = _errors(restitution)
    assert len(errors.after) >= 10
    worst_straight = max(p for p, _ in errors.straight)
    assert max(p for impact in errors.after for p, _ in impact[:2]) <= worst_straight * 1.05  # measured 0.96-1.00
    assert max(impact[1][1] for impact in errors.after) <= 0.05  # the second frame after each impact


def test_without_impact_handling_the_filter_smooths_through_the_impacts() -> None:
    """What the impact gate is for: the same walls lag by several times the straight runs' errors."""
    errors = _errors(0.6, impact_gate=0.0)
    worst_straight = max(p for p, _ in errors.straight)
    assert max(p for impact in errors.after for p, _ in impact[:2]) > 2 * worst_straight


def test_a_measurement_far_from_the_prediction_restarts_from_the_last_two() -> None:
    dt = 1 / 60
    kalman = ConstantVelocityFilter(acceleration_noise=3.0, measurement_noise=3e-4, initial_velocity_std=0.3, impact_gate=3.0)
    for i in range(60):
        assert not kalman.update(0.3 * i * dt, 0.0, dt)
    x = 0.3 * 59 * dt
    assert kalman.update(x - 0.1 * dt, 0.0, dt)  # reversed at the last frame's instant: 0.3 m/s to -0.1 m/s
    _, _, vx, _ = kalman.state()
    assert vx == pytest.approx(-0.1, abs=1e-9)  # the two measurements' velocity, not the old one
    assert not kalman.update(x - 0.2 * dt, 0.0, dt)  # which the next measurement confirms
    assert kalman.state()[2] == pytest.approx(-0.1, abs=1e-3)
