"""Tracking the marble in simulated camera images against the simulator's ground truth."""

from __future__ import annotations

import math

import cv2
import numpy as np
import pytest

from lfo_sim_bridge.maze.render import MazeRenderer, RenderParams
from lfo_vision.lens import Lens
from lfo_vision.tracker import BlobTracker, FrameError

from .conftest import CAMERA, LAYOUT, rms, shipped_tracker_params

FRAME_NS = round(1e9 / 60)
LENS = Lens(CAMERA.matrix)


@pytest.mark.parametrize('render', [RenderParams(), RenderParams(blur=True, lighting_gain=0.7),
                                    RenderParams(lighting_gain=1.3, noise_std=4.0)],
                         ids=['nominal', 'blur-dim', 'bright-noisy'])
def test_a_whole_game_is_tracked_within_a_millimetre_and_two_centimetres_per_second(game, render, rng) -> None:
    renderer = MazeRenderer(LAYOUT, CAMERA, render, rng)
    tracker = BlobTracker(shipped_tracker_params(), LENS)
    position_errors, velocity_errors = [], []
    for frame in game:
        result = tracker.process(renderer.render(frame.tilt, (frame.x, frame.y)), frame.stamp_ns)
        assert result.calibrated
        [state] = result.states  # seen in every frame
        assert state.stamp_ns == frame.stamp_ns and state.frame_id == 'board'
        position_errors.append(math.hypot(state.x - frame.x, state.y - frame.y))
        velocity_errors.append(math.hypot(state.vx - frame.vx, state.vy - frame.vy))
    assert len(game) > 20 * 60
    assert rms(position_errors) <= 0.001
    assert rms(velocity_errors[10:]) <= 0.02  # after the filter's first few frames


def test_a_hidden_marble_is_reported_lost_and_reacquired_within_two_frames(game, rng) -> None:
    renderer = MazeRenderer(LAYOUT, CAMERA, RenderParams(), rng)
    tracker = BlobTracker(shipped_tracker_params(), LENS)
    hidden = range(600, 630)  # 0.5 s
    lost_at = found_at = None
    for i, frame in enumerate(game[:700]):
        visible = i not in hidden
        result = tracker.process(renderer.render(frame.tilt, (frame.x, frame.y) if visible else None), frame.stamp_ns)
        if not visible:
            assert result.states == []  # nothing stale is published as fresh
        if 'marble' in result.lost:
            lost_at = i
        if i >= hidden.stop and result.states and found_at is None:
            found_at = i
            assert math.hypot(result.states[0].x - frame.x, result.states[0].y - frame.y) < 0.002
    assert lost_at is not None and lost_at - hidden.start <= 0.1 * 60 + 1
    assert found_at is not None and found_at - hidden.stop < 2


def test_one_hidden_marker_does_not_break_calibration_but_two_stop_estimates(game, rng) -> None:
    tracker = BlobTracker(shipped_tracker_params(calibration_period_s=0.0), LENS)
    full = MazeRenderer(LAYOUT, CAMERA, RenderParams(), rng)
    one_hidden = MazeRenderer(LAYOUT, CAMERA, RenderParams(hidden_markers=(1,)), rng)
    two_hidden = MazeRenderer(LAYOUT, CAMERA, RenderParams(hidden_markers=(1, 3)), rng)
    errors = []
    for i, frame in enumerate(game[:400]):
        renderer = full if i < 60 else one_hidden if i < 300 else two_hidden
        result = tracker.process(renderer.render(frame.tilt, (frame.x, frame.y)), frame.stamp_ns)
        if 60 <= i < 300:
            assert result.calibrated and result.markers_seen == 3
            errors.append(math.hypot(result.states[0].x - frame.x, result.states[0].y - frame.y))
        elif i >= 300:
            assert not result.calibrated and result.states == []  # not found is reported, not guessed
    assert rms(errors) <= 0.001


def test_a_board_never_seen_with_four_markers_is_not_guessed(game, rng) -> None:
    tracker = BlobTracker(shipped_tracker_params(), LENS)
    renderer = MazeRenderer(LAYOUT, CAMERA, RenderParams(hidden_markers=(0,)), rng)
    frame = game[0]
    result = tracker.process(renderer.render(frame.tilt, (frame.x, frame.y)), frame.stamp_ns)
    assert not result.calibrated and result.states == []


def test_unusable_frames_raise_with_their_cause(rng) -> None:
    tracker = BlobTracker(shipped_tracker_params(), LENS)
    image = MazeRenderer(LAYOUT, CAMERA, RenderParams(), rng).render((0.0, 0.0), LAYOUT.start)
    tracker.process(image, 2 * FRAME_NS)
    with pytest.raises(FrameError) as error:
        tracker.process(image, FRAME_NS)
    assert error.value.cause == 'out_of_order'
    with pytest.raises(FrameError) as error:
        tracker.process(image[:, :, 0], 3 * FRAME_NS)
    assert error.value.cause == 'shape'


def _distorting_maps(distortion: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Maps that turn an ideal pinhole image into what a lens with ``distortion`` would form."""
    v, u = np.mgrid[0:CAMERA.height_px, 0:CAMERA.width].astype(np.float32)
    pixels = np.stack((u.ravel(), v.ravel()), axis=1).reshape(-1, 1, 2)
    ideal = cv2.undistortPoints(pixels, CAMERA.matrix, distortion, P=CAMERA.matrix).reshape(CAMERA.height_px, CAMERA.width, 2)
    return ideal[..., 0].astype(np.float32), ideal[..., 1].astype(np.float32)


def test_a_distorting_lens_is_corrected_from_camera_info(game, rng) -> None:
    distortion = np.array([-0.12, 0.05, 0.0, 0.0, 0.0])  # barrel distortion: 4 px at the board's corners
    map_u, map_v = _distorting_maps(distortion)
    renderer = MazeRenderer(LAYOUT, CAMERA, RenderParams(), rng)
    errors: dict[str, list[float]] = {'corrected': [], 'ignored': []}
    trackers = {'corrected': BlobTracker(shipped_tracker_params(), Lens(CAMERA.matrix, distortion)),
                'ignored': BlobTracker(shipped_tracker_params(), LENS)}
    for frame in game[:600]:
        image = cv2.remap(renderer.render(frame.tilt, (frame.x, frame.y)), map_u, map_v, cv2.INTER_LINEAR)
        for name, tracker in trackers.items():
            [state] = tracker.process(image, frame.stamp_ns).states
            errors[name].append(math.hypot(state.x - frame.x, state.y - frame.y))
    assert rms(errors['corrected']) <= 0.001
    assert rms(errors['ignored']) > 1.5 * rms(errors['corrected'])
