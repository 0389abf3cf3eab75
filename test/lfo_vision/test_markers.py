"""Markers as a real lab has them: partly covered by a finger, or raised on the board's frame."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from lfo_sim_bridge.maze.play import CameraFrame, play_demonstration
from lfo_sim_bridge.maze.render import MazeRenderer, RenderParams
from lfo_vision.config import tracker_params
from lfo_vision.lens import Lens
from lfo_vision.tracker import BlobTracker

from .conftest import CAMERA, LAYOUT, shipped_tracker_params

RAISED = 0.01  # m: markers on a board's frame


@pytest.fixture(scope='module')
def frames() -> list[CameraFrame]:
    """Four seconds of a game: the marble along the top wall into the corner by marker 1, the one covered here."""
    return play_demonstration(LAYOUT, seed=0).frames[360:600]


@dataclasses.dataclass
class Run:
    errors: list[float]
    """m, one per frame after the first"""
    markers_used: list[int]

    @property
    def rms(self) -> float:
        return math.sqrt(sum(e * e for e in self.errors) / len(self.errors))


def _track(frames: list[CameraFrame], render: RenderParams, *, first: RenderParams | None = None, **changes: object) -> Run:
    """The shipped tracker (with ``changes``) over ``frames`` rendered with ``render`` (the first with ``first``)."""
    tracker = BlobTracker(shipped_tracker_params(**changes), Lens(CAMERA.matrix))
    renderer = MazeRenderer(LAYOUT, CAMERA, render, np.random.default_rng(0))
    run = Run([], [])
    for i, frame in enumerate(frames):
        image = (MazeRenderer(LAYOUT, CAMERA, first, np.random.default_rng(0)) if i == 0 and first else renderer).render(
            frame.tilt, (frame.x, frame.y))
        result = tracker.process(image, frame.stamp_ns)
        [state] = result.states  # an estimate in every frame
        if i:
            run.errors.append(math.hypot(state.x - frame.x, state.y - frame.y))
            run.markers_used.append(result.markers_seen)
    return run


def test_a_half_covered_marker_is_left_out_and_tracking_is_as_good_as_with_it_hidden(frames) -> None:
    covered = _track(frames, RenderParams(covered_markers={1: 0.5}))  # from the first image on
    hidden = _track(frames, RenderParams(hidden_markers=(1,)), first=RenderParams())
    assert set(covered.markers_used) <= {3, 4} and covered.markers_used.count(3) > 0.9 * len(covered.markers_used)
    assert 4 not in covered.markers_used[3:]  # after the first calibration period, never used
    assert covered.rms < 0.0005
    assert covered.rms == pytest.approx(hidden.rms, abs=5e-5)
    # Taken for a whole marker, it bends the mapping by a millimetre.
    assert _track(frames, RenderParams(covered_markers={1: 0.5}), marker_radius_m=0.0).rms > 0.001


@pytest.mark.parametrize('check', [{'marker_max_elongation': 100.0, 'marker_max_spread_error': 100.0}, {'min_visible': 0.0}],
                         ids=['area alone', 'shape alone'])
def test_the_area_and_the_shape_each_refuse_a_half_covered_marker(frames, check) -> None:
    assert 4 not in _track(frames[:30], RenderParams(covered_markers={1: 0.5}), **check).markers_used[3:]


def test_a_marker_covered_too_little_to_change_its_area_much_is_refused_by_its_shape(frames) -> None:
    """A twentieth covered: the blob has about the disc's area (blur and the threshold change it as much)."""
    render = RenderParams(covered_markers={1: 0.05})
    checked = _track(frames, render)
    by_area = _track(frames, render, marker_max_elongation=100.0, marker_max_spread_error=100.0)
    assert 4 not in checked.markers_used[3:] and checked.rms < 0.0002
    assert 3 not in by_area.markers_used and by_area.rms > 1.5 * checked.rms


def test_whole_markers_are_all_used_under_blur_noise_and_dim_light(frames) -> None:
    for render in (RenderParams(blur=True, lighting_gain=0.7), RenderParams(lighting_gain=1.3, noise_std=4.0)):
        assert set(_track(frames[:60], render).markers_used) == {4}


def test_raised_markers_with_their_heights_map_the_surface_exactly(frames) -> None:
    render = RenderParams(marker_height=RAISED)
    configured = _track(frames, render, marker_heights_m=(RAISED,) * 4)
    assert configured.rms < 0.0005
    assert _track(frames, render).rms > 0.002  # taken for points on the surface: millimetres off


@pytest.mark.parametrize('marker', [{'hidden_markers': (1,)}, {'covered_markers': {1: 0.5}}], ids=['hidden', 'covered'])
def test_raised_markers_calibrate_from_three_when_one_is_hidden_or_covered(frames, marker) -> None:
    run = _track(frames, RenderParams(marker_height=RAISED, **marker), first=RenderParams(marker_height=RAISED),
                 marker_heights_m=(RAISED,) * 4)
    assert 4 not in run.markers_used[3:] and run.rms < 0.0005


def test_marker_heights_are_one_per_marker() -> None:
    values = {'markers': [-0.1, 0.1, 0.1, 0.1, 0.1, -0.1, -0.1, -0.1], 'marker_hsv_low': [100, 120, 100],
              'marker_hsv_high': [130, 255, 255], 'objects': []}
    assert tracker_params({**values, 'marker_heights_m': [0.01, 0.01, 0.0, 0.02]}).marker_heights_m == (0.01, 0.01, 0.0, 0.02)
    assert tracker_params(values).marker_heights_m == ()
    with pytest.raises(ValueError, match="'marker_heights_m': expected the height of each of the 4 markers, got 3"):
        tracker_params({**values, 'marker_heights_m': [0.01, 0.01, 0.01]})
