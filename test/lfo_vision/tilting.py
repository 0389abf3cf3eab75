"""A marble run into the board's walls while the board tilts at the maze driver's max rate, tracked against the physics' truth."""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from lfo_sim_bridge.maze.physics import MarbleParams, MarblePhysics
from lfo_sim_bridge.maze.render import MazeRenderer, RenderParams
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
    """(position m, velocity m/s) on frames 10 or more from any impact (from frame 30 on)."""
    after: list[list[tuple[float, float]]]
    """Per impact, the frames from the first after it on."""
    stopped: list[tuple[float, float]]
    """The first three frames after each time the board stops turning, away from impacts."""


def run_into_walls(restitution: float, *, tilts: tuple[tuple[float, float], ...] = TILTS, start: tuple[float, float] = (0.0, 0.0),
                   frames: int = FRAMES, skip: int = 0, **tracker: float) -> Errors:
    """The tracker's errors on the shaded marble, rendered as the simulator does, the board from ``start`` aimed at each
    tilt in ``tilts`` in turn; the first ``skip`` images not tracked, which moves the refreshes by as many images."""
    physics = MarblePhysics(BOX, MarbleParams(restitution=restitution))
    physics.place(0.0, 0.0)
    renderer = MazeRenderer(BOX, CAMERA, RenderParams(), np.random.default_rng(0))
    blob_tracker = BlobTracker(shipped_tracker_params(**tracker), Lens(CAMERA.matrix))
    truth, errors, turning = [], [], []
    tilt = start
    for i in range(frames):
        before, target = tilt, tilts[(i // 45) % len(tilts)]
        tilt = (before[0] + max(-TILT_STEP, min(TILT_STEP, target[0] - before[0])),
                before[1] + max(-TILT_STEP, min(TILT_STEP, target[1] - before[1])))
        physics.advance(before, tilt, 20)
        state = physics.state
        truth.append(state)
        turning.append(tilt != before)
        if i < skip:
            errors.append((math.nan, math.nan))
            continue
        [estimate] = blob_tracker.process(renderer.render(tilt, (state.x, state.y)), round((i + 1) * 1e9 / 60)).states
        errors.append((math.hypot(estimate.x - state.x, estimate.y - state.y),
                       math.hypot(estimate.vx - state.vx, estimate.vy - state.vy)))
    impacts = [i for i in range(1, frames) if math.hypot(truth[i].vx - truth[i - 1].vx, truth[i].vy - truth[i - 1].vy) > 0.05]
    near = {j for i in impacts for j in range(i - 1, i + 10)}
    stops = {j for i in range(31, frames) if turning[i - 1] and not turning[i] for j in range(i, min(i + 3, frames))}
    return Errors(straight=[e for j, e in enumerate(errors) if j >= 30 and j not in near],
                  after=[errors[i:i + 3] for i in impacts if i + 3 <= frames],
                  stopped=[errors[j] for j in sorted(stops - near)])
