"""blob_tracker configured by config/hockey/vision.yaml on the rendered head camera, against the scene's truth."""

from __future__ import annotations

import pytest

from lfo_sim_bridge.hockey.physics import PuckState
from lfo_sim_bridge.hockey.render import HeadCameraParams
from lfo_sim_bridge.hockey.vision_check import Accuracy, Cell, load_cell, measure, played_frames, scripted_frames
from support.ros_graph import REPO_ROOT


@pytest.fixture(scope='module')
def cell() -> Cell:
    return load_cell(REPO_ROOT / 'config' / 'hockey')


def test_the_objects_planes_are_the_tables_top_faces(cell: Cell) -> None:
    heights = {spec.name: spec.radius_m for spec in cell.tracker.objects}
    assert heights == {'puck': cell.table.puck_height, 'robot_paddle': cell.table.mallet_height,
                       'person_paddle': cell.table.mallet_height}


@pytest.fixture(scope='module')
def accuracy(cell: Cell) -> Accuracy:
    return measure(cell, list(scripted_frames(cell, 300, seed=1)))


def test_puck_accuracy_on_the_far_half_with_the_head_moving(accuracy: Accuracy) -> None:
    assert len(accuracy.errors['far']) > 60
    assert accuracy.rms('far') <= 0.008


def test_puck_accuracy_on_the_robots_half_with_the_head_moving(accuracy: Accuracy) -> None:
    assert accuracy.rms('robot') <= 0.003


@pytest.fixture(scope='module')
def played(cell: Cell) -> Accuracy:
    return measure(cell, list(played_frames(cell, 8.0, seed=1)))


def test_puck_accuracy_over_played_physics_with_the_head_following_the_puck(played: Accuracy) -> None:
    """The person shooting at the idle arm: rim and mallet impacts, the puck under the arm, the head turning to it."""
    assert len(played.errors['robot']) > 100 and len(played.errors['far']) > 50
    assert played.rms('robot') <= 0.003
    assert played.rms('far') <= 0.008
    assert played.uncalibrated == 0  # at least four markers all the while (and never a mapping from fewer)


def test_the_puck_hidden_by_the_arm_is_lost_and_found_again(cell: Cell) -> None:
    camera = cell.head_camera()
    tracker = cell.blob_tracker()
    q = cell.humanoid.configuration({'head_tilt': 0.9, 'r_shoulder_pitch': -0.9, 'r_elbow': -0.8})
    hand = cell.humanoid.frame_poses(q, ['r_hand'])['r_hand'][1]
    _, position = camera.camera_pose(q)
    under = position + (hand - position) * position[2] / (position[2] - hand[2])
    puck_at = [(0.2, 0.0)] * 10 + [(float(under[0]), float(under[1]))] * 10 + [(0.2, 0.1)] * 10
    lost, found, estimates_while_hidden = [], [], 0
    for i, (x, y) in enumerate(puck_at):
        result = tracker.process(camera.render(q, PuckState(x, y, 0.0, 0.0, 0.0), None, None), (i + 1) * 16_666_667)
        lost += [i for name in result.lost if name == 'puck']
        found += [i for name in result.found if name == 'puck']
        estimates_while_hidden += 10 <= i < 20 and any(s.object_name == 'puck' for s in result.states)
    assert found[0] < 3 and len(lost) == 1 and 10 <= lost[0] < 20 and estimates_while_hidden == 0
    assert found[-1] == 20


def test_no_estimate_from_fewer_than_four_markers(cell: Cell) -> None:
    q = cell.humanoid.configuration({'head_tilt': 0.9})
    puck = PuckState(0.2, 0.0, 0.0, 0.0, 0.0)
    three = cell.head_camera(HeadCameraParams(hidden_markers=(0, 2, 4)))
    four = cell.head_camera(HeadCameraParams(hidden_markers=(0, 2)))
    tracker = cell.blob_tracker()
    assert tracker.process(four.render(q, puck, None, None), 1).calibrated
    for i in range(2, 6):
        result = tracker.process(three.render(q, puck, None, None), i)
        assert not result.calibrated and result.states == []
    # The maze's behaviour (pose from three by P3P) is still there for a configuration that asks for it.
    permissive = cell.blob_tracker(min_markers=3)
    permissive.process(four.render(q, puck, None, None), 1)
    assert permissive.process(three.render(q, puck, None, None), 2).calibrated


def test_puck_accuracy_in_a_dimmer_warmer_room(cell: Cell) -> None:
    """The table's reference colours carry the colour ranges into other light, with the head moving."""
    frames = list(scripted_frames(cell, 150, seed=1))
    nominal = measure(cell, frames)
    camera = cell.head_camera()
    camera.set_lighting(0.6, (0.8, 0.95, 1.15))
    tracker = cell.blob_tracker()
    dim = measure(cell, frames, camera=camera, tracker=tracker)
    assert dim.uncalibrated == 0
    assert dim.missing == nominal.missing  # only where the arm hides the puck, as in nominal light
    assert dim.rms('robot') <= 0.003
    assert tracker.illuminant is not None
    assert tracker.illuminant.gains == pytest.approx((0.48, 0.57, 0.69), rel=0.03)
