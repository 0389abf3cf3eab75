"""Surface calibration geometry, calibration files, and image messages the tracker refuses."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yaml
from sensor_msgs.msg import Image

from lfo_sim_bridge.camera import raw_image, surface_rotation
from lfo_sim_bridge.maze.render import RenderParams
from lfo_vision.calibration import SurfaceCalibration
from lfo_vision.camera_info import CalibrationError, load_calibration
from lfo_vision.config import load_tracker_params
from lfo_vision.images import BAYER_TO_BGR, image_to_bgr
from lfo_vision.tracker import FrameError
from support.ros_graph import REPO_ROOT

from .conftest import CAMERA, LAYOUT


@pytest.mark.parametrize('tilt', [(0.0, 0.0), (0.05, -0.03), (-0.06, 0.06)])
def test_a_point_above_the_surface_maps_back_to_where_it_is(tilt: tuple[float, float]) -> None:
    matrix = CAMERA.matrix
    calibration = SurfaceCalibration(CAMERA.surface_homography(*tilt), np.linalg.inv(matrix), matrix, 4)
    for x, y in [(0.12, 0.1), (-0.13, -0.1), (0.0, 0.0)]:
        u, v, _ = CAMERA.project(surface_rotation(*tilt) @ np.array([x, y, LAYOUT.marble_radius]))
        assert calibration.image_to_surface(u, v, height=LAYOUT.marble_radius) == pytest.approx((x, y), abs=1e-9)
        # Mapped as if on the surface, the same pixel is off by the parallax the correction removes.
        flat = calibration.image_to_surface(u, v)
        assert np.hypot(flat[0] - x, flat[1] - y) > 1e-4 or (x, y) == (0.0, 0.0)


def test_the_tracker_config_uses_the_layouts_markers() -> None:
    path = REPO_ROOT / 'config' / 'maze' / 'vision.yaml'
    config = yaml.safe_load(path.read_text())['blob_tracker']['ros__parameters']
    assert 'markers' not in config and load_tracker_params(path).markers == LAYOUT.markers  # read from the layout
    assert config['marble']['radius_m'] == LAYOUT.marble_radius
    assert config['marker_radius_m'] == RenderParams().marker_radius  # what the simulator draws


def test_the_shipped_calibration_loads() -> None:
    calibration = load_calibration(REPO_ROOT / 'config' / 'maze' / 'camera.yaml')
    assert (calibration.width, calibration.height) == (640, 480)
    assert calibration.k[0] == CAMERA.fx and calibration.k[2] == CAMERA.cx


@pytest.mark.parametrize(
    ('change', 'reason'),
    [
        (lambda d: d.pop('camera_matrix'), 'camera_matrix must be {rows, cols, data}'),
        (lambda d: d['camera_matrix'].update(rows=2), 'camera_matrix must be 3x3'),
        (lambda d: d['projection_matrix']['data'].pop(), 'projection_matrix has 11 values for 3x4'),
        (lambda d: d['camera_matrix']['data'].__setitem__(0, 'x'), "holds 'x'"),
        (lambda d: d['camera_matrix']['data'].__setitem__(0, -1.0), 'positive fx, fy'),
        (lambda d: d.update(image_width=0), 'image_width and image_height must be positive'),
    ],
)
def test_a_bad_calibration_file_is_named(tmp_path: Path, change, reason: str) -> None:
    document = yaml.safe_load((REPO_ROOT / 'config' / 'maze' / 'camera.yaml').read_text())
    change(document)
    path = tmp_path / 'camera.yaml'
    path.write_text(yaml.safe_dump(document))
    with pytest.raises(CalibrationError) as error:
        load_calibration(path)
    assert reason in str(error.value) and str(path) in str(error.value)


def _image(encoding: str = 'bgr8', width: int = 4, height: int = 2, step: int | None = None, size: int | None = None) -> Image:
    step = width * 3 if step is None else step
    msg = Image(width=width, height=height, encoding=encoding, step=step)
    msg.data.frombytes(bytes(range(step * height if size is None else size)))
    return msg


def test_bgr8_is_a_view_and_rgb8_is_converted() -> None:
    bgr = image_to_bgr(_image())
    assert bgr.shape == (2, 4, 3) and bgr[0, 0].tolist() == [0, 1, 2]
    assert image_to_bgr(_image('rgb8'))[0, 0].tolist() == [2, 1, 0]
    padded = image_to_bgr(_image(step=16))  # rows padded beyond width * 3
    assert padded.shape == (2, 4, 3) and padded[1, 0].tolist() == [16, 17, 18]


@pytest.mark.parametrize('encoding', BAYER_TO_BGR)
def test_a_bayer_image_is_demosaiced_to_the_colours_its_filter_saw(encoding: str) -> None:
    """A flat colour under each 2x2 filter layout (the layout's name: its top-left block, row by row)."""
    bgr = (30, 120, 220)
    seen = {'r': bgr[2], 'g': bgr[1], 'b': bgr[0]}
    block = encoding.removeprefix('bayer_').removesuffix('8')
    raw = np.array([[seen[block[0]], seen[block[1]]], [seen[block[2]], seen[block[3]]]], np.uint8)
    msg = Image(width=8, height=6, encoding=encoding, step=8)
    msg.data.frombytes(np.tile(raw, (3, 4)).tobytes())
    image = image_to_bgr(msg)
    assert image.shape == (6, 8, 3) and image[3, 4].tolist() == list(bgr)


def test_the_simulated_bayer_camera_sends_what_the_tracker_reads_back() -> None:
    frame = np.full((6, 8, 3), (40, 170, 90), np.uint8)  # flat: interpolation gives every channel back
    raw = raw_image(frame, 'bayer_rggb8')
    msg = Image(width=8, height=6, encoding='bayer_rggb8', step=raw.strides[0])
    msg.data.frombytes(raw.tobytes())
    assert raw.shape == (6, 8) and (image_to_bgr(msg) == frame).all()
    assert raw_image(frame, 'bgr8') is frame


@pytest.mark.parametrize(
    ('msg', 'cause'),
    [(_image('mono8'), 'encoding'), (_image('bgr16'), 'encoding'), (_image(width=0, height=0), 'empty'),
     (_image(size=20), 'size'), (_image(step=10), 'size'), (_image('bayer_rggb8', width=3, step=3), 'size')],
)
def test_images_the_tracker_cannot_use_are_refused_with_a_cause(msg: Image, cause: str) -> None:
    with pytest.raises(FrameError) as error:
        image_to_bgr(msg)
    assert error.value.cause == cause
