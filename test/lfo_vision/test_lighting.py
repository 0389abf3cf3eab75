"""The marble tracked in the light a lab has: dimmer, brighter, bluish, warm, drifting during a session.

Each light is shown on its own part of a demonstrated game (together they cover all of it), rendered
with the shaded ball, and tracked with the shipped configuration, whose colour ranges were written
for nominal light.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pytest

from lfo_sim_bridge.maze.play import CameraFrame
from lfo_sim_bridge.maze.render import MazeRenderer, RenderParams
from lfo_vision.config import tracker_params
from lfo_vision.lens import Lens
from lfo_vision.lighting import Illuminant, choose_reference_points
from lfo_vision.tracker import BlobTracker

from .conftest import CAMERA, LAYOUT, rms, shipped_tracker_params

LENS = Lens(CAMERA.matrix)
FRAMES = 300  # 5 s of play per light
NEUTRAL = (1.0, 1.0, 1.0)
BLUE = (1.25, 1.0, 0.8)  # b, g, r: daylight through a window
WARM = (0.75, 0.95, 1.2)  # an incandescent lamp


@dataclass(frozen=True)
class Light:
    gain: float
    cast: tuple[float, float, float] = NEUTRAL
    drift_to: tuple[float, tuple[float, float, float]] | None = None
    """Where the light has drifted to, linearly, by the last frame."""
    switched_at: float | None = None
    """Or the part of the frames after which it is ``drift_to`` at once (a lamp switched off)."""

    def at(self, fraction: float) -> tuple[float, tuple[float, float, float]]:
        if self.drift_to is None:
            return self.gain, self.cast
        gain, cast = self.drift_to
        if self.switched_at is not None:
            return (gain, cast) if fraction >= self.switched_at else (self.gain, self.cast)
        return (self.gain + fraction * (gain - self.gain),
                tuple(a + fraction * (b - a) for a, b in zip(self.cast, cast, strict=True)))  # type: ignore[return-value]


LIGHTS = {
    'half': Light(0.5), 'dim': Light(0.7), 'nominal': Light(1.0), 'bright': Light(1.5),
    'blue-dim': Light(0.8, BLUE), 'warm': Light(1.0, WARM),
    'drift': Light(1.3, NEUTRAL, drift_to=(0.6, WARM)),  # a sunny window clouding over as the lamps take over
    'switched': Light(1.0, NEUTRAL, drift_to=(0.5, NEUTRAL), switched_at=0.5),  # half the lamps switched off
}


@dataclass
class Run:
    errors: list[float]
    unseen: int
    gains: tuple[float, float, float] | None


def _track(game: list[CameraFrame], light: Light, part: int, frames: int = FRAMES, **params: object) -> Run:
    """Part ``part`` of the game (of len(LIGHTS)) in ``light``, tracked with the shipped parameters changed by ``params``."""
    start = part * (len(game) - FRAMES) // (len(LIGHTS) - 1)
    gain, cast = light.at(0.0)
    renderer = MazeRenderer(LAYOUT, CAMERA, RenderParams(lighting_gain=gain, colour_gains=cast), np.random.default_rng(part))
    tracker = BlobTracker(shipped_tracker_params(**params), LENS)
    errors, unseen = [], 0
    for i, frame in enumerate(game[start:start + frames]):
        renderer.set_lighting(*light.at(i / (frames - 1)))
        result = tracker.process(renderer.render(frame.tilt, (frame.x, frame.y)), frame.stamp_ns)
        if not result.states:
            unseen += 1
            continue
        [state] = result.states
        errors.append(math.hypot(state.x - frame.x, state.y - frame.y))
    return Run(errors, unseen, tracker.illuminant.gains if tracker.illuminant else None)


@pytest.mark.parametrize('name', list(LIGHTS))
def test_the_marble_is_tracked_in_every_frame_within_half_a_millimetre(game, name) -> None:
    light = LIGHTS[name]
    run = _track(game, light, list(LIGHTS).index(name))
    assert run.unseen == 0
    assert rms(run.errors) <= 0.0005
    gain, cast = light.at(1.0)  # the light it ended in is the light it measured
    assert run.gains == pytest.approx(tuple(gain * c for c in cast), rel=0.03)


def test_without_reference_colours_the_marble_is_not_found_in_half_the_light(game) -> None:
    """What the light's correction is for: the same ranges on the uncorrected image miss the dimmed ball."""
    raw = _track(game, LIGHTS['half'], 0, frames=60, reference_points=(), reference_bgr=())
    assert raw.unseen == 60


def _board(render: RenderParams, rng: np.random.Generator) -> tuple[np.ndarray, BlobTracker]:
    """An image of the level board with the marble at (0, 0.06) and a tracker calibrated on it."""
    image = MazeRenderer(LAYOUT, CAMERA, render, rng).render((0.0, 0.0), (0.0, 0.06)).copy()
    tracker = BlobTracker(shipped_tracker_params(), LENS)
    assert tracker.process(image, 1).calibrated
    return image, tracker


def test_the_shipped_reference_colours_are_what_the_simulated_camera_shows(rng) -> None:
    params = shipped_tracker_params()
    image = MazeRenderer(LAYOUT, CAMERA, RenderParams(), rng).render((0.0, 0.0), None)
    homography = CAMERA.surface_homography(0.0, 0.0)
    for (x, y), reference in zip(params.reference_points, params.reference_bgr, strict=True):
        u, v, w = homography @ (x, y, 1.0)
        column, row = round(u / w), round(v / w)
        seen = image[row - 2:row + 3, column - 2:column + 3].reshape(-1, 3).mean(axis=0)
        assert seen == pytest.approx(reference, abs=3.0)


def test_reference_points_are_on_the_surface_away_from_the_marble_on_several_colours(rng) -> None:
    image, tracker = _board(RenderParams(), rng)
    marble = (*tracker.calibration.surface_to_image(0.0, 0.06, height=LAYOUT.marble_radius), 12.0)
    points, colours = choose_reference_points(image, tracker.calibration, avoid=[marble], region=LAYOUT.markers)
    assert len(points) == 48
    for x, y in points:
        assert abs(x) <= 0.136 and abs(y) <= 0.1135  # within the markers (to a pixel)
        assert math.dist(tracker.calibration.surface_to_image(x, y), marble[:2]) > marble[2] + 2  # its colour not the ball's
    assert len({tuple(round(c / 40) for c in colour) for colour in colours}) >= 3  # board, walls, goal


def test_the_light_is_measured_with_a_hand_over_a_third_of_the_reference_points(rng) -> None:
    params = shipped_tracker_params()
    reference_image, tracker = _board(RenderParams(), rng)
    calibration = tracker.calibration
    image, _ = _board(RenderParams(lighting_gain=0.6, colour_gains=WARM), rng)
    pixels = [calibration.surface_to_image(x, y) for x, y in params.reference_points]
    left = sorted(u for u, _ in pixels)[len(pixels) // 3]
    image[:, :round(left)] = (150, 180, 225)  # a hand and arm in skin colour from the left
    illuminant = Illuminant(params.reference_points, params.reference_bgr)
    assert illuminant.update(image, calibration)
    assert illuminant.gains == pytest.approx(tuple(0.6 * c for c in WARM), rel=0.03)
    corrected = illuminant.normalise(image)
    for (u, v), reference in zip(pixels, params.reference_bgr, strict=True):
        if u > left + 3:  # as the colour ranges were written for
            seen = corrected[round(v) - 2:round(v) + 3, round(u) - 2:round(u) + 3].reshape(-1, 3).mean(axis=0)
            assert seen == pytest.approx(reference, abs=4.0)
    assert illuminant.update(reference_image, calibration)
    assert illuminant.gains == pytest.approx(NEUTRAL, rel=0.02)
    assert illuminant.normalise(reference_image) is reference_image  # nominal light costs nothing


def test_reference_colours_must_pair_with_their_points() -> None:
    values = {'markers': [-0.1, 0.1, 0.1, 0.1, 0.1, -0.1, -0.1, -0.1], 'marker_hsv_low': [100, 120, 100],
              'marker_hsv_high': [130, 255, 255], 'objects': [],
              'reference_points': [0.0, 0.0, 0.01, 0.0], 'reference_bgr': [100.0, 100.0, 100.0]}
    with pytest.raises(ValueError, match='reference_bgr'):
        tracker_params(values)
    parsed = tracker_params({**values, 'reference_bgr': [100.0, 110.0, 120.0, 90.0, 95.0, 99.0]})
    assert parsed.reference_points == ((0.0, 0.0), (0.01, 0.0))
    assert parsed.reference_bgr == ((100.0, 110.0, 120.0), (90.0, 95.0, 99.0))
