"""The head camera draws the table's markers and the objects where the camera model puts them, and the arm hides the puck."""

from __future__ import annotations

import cv2
import numpy as np
import pytest

from lfo_sim_bridge.hockey.physics import PaddleState, PuckState
from lfo_sim_bridge.hockey.render import HeadCameraParams
from lfo_sim_bridge.hockey.vision_check import Cell, load_cell
from support.ros_graph import REPO_ROOT


@pytest.fixture(scope='module')
def cell() -> Cell:
    return load_cell(REPO_ROOT / 'config' / 'hockey')


def _centroid(image: np.ndarray, low: tuple[int, int, int], high: tuple[int, int, int]) -> tuple[float, float, float]:
    mask = cv2.inRange(cv2.cvtColor(image, cv2.COLOR_BGR2HSV), low, high)
    m = cv2.moments(mask, binaryImage=True)
    return (m['m10'] / m['m00'], m['m01'] / m['m00'], m['m00']) if m['m00'] else (np.nan, np.nan, 0.0)


@pytest.mark.parametrize(('pan', 'tilt'), [(0.0, 0.9), (0.3, 1.0), (-0.25, 0.8)])
def test_markers_and_puck_appear_where_the_model_projects_them(cell: Cell, pan: float, tilt: float) -> None:
    camera = cell.head_camera(HeadCameraParams(noise_std=0.0))
    q = cell.humanoid.configuration({'head_pan': pan, 'head_tilt': tilt})
    image = camera.render(q, PuckState(0.2, -0.1, 0.0, 0.0, 0.0), None, None)
    u, v, area = _centroid(image, (20, 150, 150), (35, 255, 255))
    (expected,), _ = camera.project(q, np.array([0.2, -0.1, cell.table.puck_height]))
    assert area > 50 and np.hypot(u - expected[0], v - expected[1]) < 0.5
    pixels, _ = camera.project(q, np.column_stack((np.array(cell.tracker.markers), np.zeros(6))))
    hsv = cv2.cvtColor(image, cv2.COLOR_BGR2HSV)
    inside = [(pu, pv) for pu, pv in pixels if 3 <= pu < 637 and 3 <= pv < 477]
    assert len(inside) >= 4
    for pu, pv in inside:
        assert 100 <= hsv[round(pv), round(pu)][0] <= 130  # a marker's blue at its projected centre


def test_the_view_moves_with_the_head(cell: Cell) -> None:
    camera = cell.head_camera(HeadCameraParams(noise_std=0.0))
    centres = []
    for pan in (0.0, 0.2):
        image = camera.render(cell.humanoid.configuration({'head_pan': pan, 'head_tilt': 0.9}),
                              PuckState(0.0, 0.0, 0.0, 0.0, 0.0), None, None)
        centres.append(_centroid(image, (20, 150, 150), (35, 255, 255))[0])
    assert centres[1] > centres[0] + 30  # turning left moves the scene right in the image


def test_the_arm_hides_the_puck_under_the_hand(cell: Cell) -> None:
    camera = cell.head_camera(HeadCameraParams(noise_std=0.0))
    q = cell.humanoid.configuration({'head_tilt': 0.9, 'r_shoulder_pitch': -0.9, 'r_elbow': -0.8})
    hand = cell.humanoid.frame_poses(q, ['r_hand'])['r_hand'][1]
    # The puck on the table where the hand is between it and the camera.
    _, position = camera.camera_pose(q)
    on_table = position + (hand - position) * position[2] / (position[2] - hand[2])
    hidden = camera.render(q, PuckState(float(on_table[0]), float(on_table[1]), 0.0, 0.0, 0.0), None, None)
    assert _centroid(hidden, (20, 150, 150), (35, 255, 255))[2] == 0
    seen = camera.render(q, PuckState(0.3, 0.3, 0.0, 0.0, 0.0), None, None)
    assert _centroid(seen, (20, 150, 150), (35, 255, 255))[2] > 50


def test_a_fast_puck_is_blurred_along_its_motion_about_its_position(cell: Cell) -> None:
    camera = cell.head_camera(HeadCameraParams(noise_std=0.0))
    q = cell.humanoid.configuration({'head_tilt': 0.9})
    still = _centroid(camera.render(q, PuckState(-0.5, 0.0, 0.0, 0.0, 0.0), None, None), (20, 150, 150), (35, 255, 255))
    moving = camera.render(q, PuckState(-0.5, 0.0, 0.0, 4.0, 0.0), None, None)
    u, v, _ = _centroid(moving, (20, 150, 150), (35, 255, 255))
    assert np.hypot(u - still[0], v - still[1]) < 0.5
    mask = cv2.inRange(cv2.cvtColor(moving, cv2.COLOR_BGR2HSV), (20, 40, 100), (35, 255, 255))
    _, _, w, _ = cv2.boundingRect(mask)
    still_mask = cv2.inRange(cv2.cvtColor(camera.render(q, PuckState(-0.5, 0.0, 0.0, 0.0, 0.0), None, None),
                                          cv2.COLOR_BGR2HSV), (20, 40, 100), (35, 255, 255))
    assert w >= cv2.boundingRect(still_mask)[2] + 3  # smeared sideways: 16 mm in the 4 ms exposure


def test_the_background_is_not_redrawn_while_the_head_is_still(cell: Cell) -> None:
    """Drawn for the first frame and kept with the second, which finds the head still; then only copied."""
    camera = cell.head_camera()
    q = cell.humanoid.configuration({'head_tilt': 0.9})
    drawn = []
    for i in range(6):
        image = camera.render(q, PuckState(0.01 * i, 0.0, 1.0, 0.0, 0.0), PaddleState(-0.6, 0.0, 0.0, 0.0, 0.0), None).copy()
        drawn.append(camera.backgrounds_drawn)
    assert drawn == [1, 2, 2, 2, 2, 2]
    moved = camera.render(cell.humanoid.configuration({'head_tilt': 0.95}), None, None, None).copy()
    assert camera.backgrounds_drawn == 3 and not np.array_equal(moved, image)
