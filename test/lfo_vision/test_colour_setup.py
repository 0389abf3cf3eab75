"""vision_setup on the simulated cells: the file it writes tracks as well as the hand-tuned one, no colour written by hand."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import cv2
import numpy as np
import pytest
import yaml

from lfo_msgs_py.paramfile import node_parameters
from lfo_sim_bridge.hockey.physics import PaddleState, PuckState
from lfo_sim_bridge.hockey.render import HeadCameraParams
from lfo_sim_bridge.hockey.vision_check import Cell, load_cell, measure, scripted_frames
from lfo_sim_bridge.maze.play import CameraFrame, play_demonstration
from lfo_sim_bridge.maze.render import MazeRenderer, RenderParams
from lfo_vision.colour_setup import Setup, SetupError, set_up_colours
from lfo_vision.config import load_tracker_params
from lfo_vision.lens import Lens
from lfo_vision.nodes.vision_setup import main
from lfo_vision.tracker import BlobTracker
from support.ros_graph import REPO_ROOT

from .conftest import CAMERA, LAYOUT

LENS = Lens(CAMERA.matrix)
MAZE_VISION = REPO_ROOT / 'config' / 'maze' / 'vision.yaml'
HOCKEY_VISION = REPO_ROOT / 'config' / 'hockey' / 'vision.yaml'


def _without_colours(path: Path) -> dict[str, Any]:
    """The cell's vision file with every colour range taken out: the set-up must find them all."""
    values = node_parameters(yaml.safe_load(path.read_text()), 'blob_tracker')
    return {key: value for key, value in values.items() if 'hsv' not in key and not key.startswith('reference_')}


def _still(renderer: MazeRenderer, at: tuple[float, float] | None, count: int = 5) -> list[np.ndarray]:
    return [renderer.render((0.0, 0.0), at).copy() for _ in range(count)]


@pytest.fixture(scope='module')
def game() -> list[CameraFrame]:
    return play_demonstration(LAYOUT, seed=0).frames[:300]


@pytest.fixture(scope='module')
def maze_setup() -> Setup:
    renderer = MazeRenderer(LAYOUT, CAMERA, RenderParams(), np.random.default_rng(3))
    return set_up_colours(_still(renderer, (0.05, -0.04)), template=_without_colours(MAZE_VISION), lens=LENS)


def test_the_maze_set_up_finds_the_markers_and_the_marble_where_they_are(maze_setup: Setup) -> None:
    [marble] = maze_setup.objects
    assert math.hypot(marble.x - 0.05, marble.y + 0.04) < 0.001
    assert 0.8 < marble.area_px / marble.expected_area_px < 1.25
    assert maze_setup.params.objects[0].colour.low[0] > maze_setup.params.objects[0].colour.high[0]  # red: wraps
    assert len(maze_setup.reference_points) == len(maze_setup.reference_bgr) > 8


@pytest.mark.parametrize('light', [(1.0, (1.0, 1.0, 1.0)), (0.5, (1.0, 1.0, 1.0)), (1.5, (1.0, 1.0, 1.0)),
                                   (1.0, (1.25, 1.0, 0.8)), (1.0, (0.8, 1.0, 1.2))],
                         ids=['as-set-up', 'half', 'one-and-a-half', 'blue', 'warm'])
def test_the_maze_file_it_writes_tracks_a_game_within_half_a_millimetre_every_frame(
        maze_setup: Setup, game: list[CameraFrame], light: tuple[float, tuple[float, float, float]]) -> None:
    """In a light other than the set-up's too: the reference colours it wrote let the tracker take the light out."""
    renderer = MazeRenderer(LAYOUT, CAMERA, RenderParams(), np.random.default_rng(1))
    renderer.set_lighting(*light)
    tracker = BlobTracker(maze_setup.params, LENS)
    errors = []
    for frame in game:
        result = tracker.process(renderer.render(frame.tilt, (frame.x, frame.y)), frame.stamp_ns)
        [state] = result.states  # found in every frame
        errors.append(math.hypot(state.x - frame.x, state.y - frame.y))
    assert math.sqrt(np.mean(np.square(errors))) <= 0.0005


def test_a_hidden_marker_is_named_with_where_it_should_be() -> None:
    renderer = MazeRenderer(LAYOUT, CAMERA, RenderParams(hidden_markers=(2,)), np.random.default_rng(0))
    seen = r'3 of the 4 markers seen in one colour; marker 2 at \(0.135, -0.1125\) m, expected near pixel .*: not seen'
    with pytest.raises(SetupError, match=seen):
        set_up_colours(_still(renderer, LAYOUT.start), template=_without_colours(MAZE_VISION), lens=LENS)


def test_a_marble_not_in_view_is_named_with_what_to_do() -> None:
    renderer = MazeRenderer(LAYOUT, CAMERA, RenderParams(), np.random.default_rng(0))
    with pytest.raises(SetupError, match=r'marble: no blob of its size .* put it on the surface, in view'):
        set_up_colours(_still(renderer, None), template=_without_colours(MAZE_VISION), lens=LENS)


@pytest.fixture(scope='module')
def cell() -> Cell:
    return load_cell(REPO_ROOT / 'config' / 'hockey')


def _hockey_still(cell: Cell, params: HeadCameraParams | None = None) -> list[np.ndarray]:
    camera = cell.head_camera(params)
    q = cell.humanoid.configuration({'head_tilt': 0.9})
    scene = PuckState(-0.2, 0.1, 0.0, 0.0, 0.0), PaddleState(-0.55, -0.1, 0.0, 0.0, 0.0), PaddleState(0.5, 0.0, 0.0, 0.0, 0.0)
    return [camera.render(q, *scene).copy() for _ in range(4)]


def test_the_hockey_file_tracks_the_puck_within_the_hockey_tests_bounds(cell: Cell) -> None:
    lens = Lens(cell.camera.matrix)
    setup = set_up_colours(_hockey_still(cell), template=_without_colours(HOCKEY_VISION), lens=lens,
                           at={'robot_paddle': (-0.55, -0.1)})
    assert {o.name: (round(o.x, 2), round(o.y, 2)) for o in setup.objects} == {
        'puck': (-0.2, 0.1), 'robot_paddle': (-0.55, -0.1), 'person_paddle': (0.5, 0.0)}
    accuracy = measure(cell, list(scripted_frames(cell, 240, seed=1)), tracker=BlobTracker(setup.params, lens))
    assert len(accuracy.errors['far']) > 50 and len(accuracy.errors['robot']) > 50
    assert accuracy.rms('far') <= 0.008 and accuracy.rms('robot') <= 0.003


def test_a_hidden_marker_of_six_is_named_where_the_others_put_it(cell: Cell) -> None:
    with pytest.raises(SetupError, match=r'not every marker is in view: marker 4 at \(-0.05, 0.2\) m: expected at pixel'):
        set_up_colours(_hockey_still(cell, HeadCameraParams(hidden_markers=(4,))), template=_without_colours(HOCKEY_VISION),
                       lens=Lens(cell.camera.matrix), at={'robot_paddle': (-0.55, -0.1)})


def test_paddles_of_one_size_are_told_apart_by_where_they_stand_never_guessed(cell: Cell) -> None:
    lens, template = Lens(cell.camera.matrix), _without_colours(HOCKEY_VISION)
    with pytest.raises(SetupError, match=r'robot_paddle: 2 blobs fit its size, at .* say which with --at robot_paddle=X,Y'):
        set_up_colours(_hockey_still(cell), template=template, lens=lens)
    # Where the template says the robot holds its paddle for the set-up, without --at.
    setup = set_up_colours(_hockey_still(cell), template={**template, 'robot_paddle.setup_at': [-0.55, -0.1]}, lens=lens)
    assert [round(o.x, 2) for o in setup.objects] == [-0.2, -0.55, 0.5]


def _write_images(directory: Path, frames: list[np.ndarray]) -> list[str]:
    directory.mkdir(parents=True, exist_ok=True)
    paths = [str(directory / f'frame_{i}.png') for i in range(len(frames))]
    for path, frame in zip(paths, frames, strict=True):
        cv2.imwrite(path, frame)
    return paths


def test_the_command_writes_a_parameter_file_the_tracker_loads_and_a_preview(tmp_path: Path, capsys: Any) -> None:
    renderer = MazeRenderer(LAYOUT, CAMERA, RenderParams(), np.random.default_rng(0))
    template = tmp_path / 'template.yaml'
    template.write_text(yaml.safe_dump({'blob_tracker': {'ros__parameters': _nested(_without_colours(MAZE_VISION))}}))
    images = _write_images(tmp_path / 'images', _still(renderer, LAYOUT.start, 3))
    output = tmp_path / 'out' / 'vision.yaml'
    code = main(['--template', str(template), '--output', str(output), '--images', *images,
                 '--camera-calibration', str(REPO_ROOT / 'config' / 'maze' / 'camera.yaml')])
    printed = capsys.readouterr().out
    assert code == 0, printed
    params = load_tracker_params(output)
    assert params.objects[0].name == 'marble' and params.marker_colour.low[0] > 90  # the markers are blue
    written = yaml.safe_load(output.read_text())['blob_tracker']['ros__parameters']
    assert 'markers' not in written and params.markers == LAYOUT.markers  # still the layout's, not a copy
    assert 'marble: at (' in printed and f'{output}: written' in printed
    preview = cv2.imread(str(output.with_suffix('.png')))
    assert preview is not None and preview.shape == (480, 640, 3)


def test_the_command_says_what_is_missing_and_exits_non_zero(tmp_path: Path, capsys: Any) -> None:
    renderer = MazeRenderer(LAYOUT, CAMERA, RenderParams(), np.random.default_rng(0))
    images = _write_images(tmp_path / 'images', _still(renderer, None, 2))
    calibration = str(REPO_ROOT / 'config' / 'maze' / 'camera.yaml')
    output = tmp_path / 'vision.yaml'
    args = ['--output', str(output), '--images', *images, '--camera-calibration', calibration]
    assert main(['--template', str(MAZE_VISION), *args]) == 1
    assert 'marble: no blob of its size' in capsys.readouterr().err and not output.exists()
    assert main(['--template', str(tmp_path / 'none.yaml'), *args]) == 2
    assert 'cannot read the template' in capsys.readouterr().err


def test_the_command_reads_its_frames_from_a_bag(tmp_path: Path, capsys: Any) -> None:
    from rosbags.rosbag2 import StoragePlugin, Writer
    from rosbags.typesys import Stores, get_typestore

    store = get_typestore(Stores.ROS2_JAZZY)
    types = store.types
    renderer = MazeRenderer(LAYOUT, CAMERA, RenderParams(), np.random.default_rng(0))
    bag = tmp_path / 'setup_bag'
    with Writer(bag, version=9, storage_plugin=StoragePlugin.MCAP) as writer:
        images = writer.add_connection('/camera/image_raw', 'sensor_msgs/msg/Image', typestore=store)
        infos = writer.add_connection('/camera/camera_info', 'sensor_msgs/msg/CameraInfo', typestore=store)
        header = types['std_msgs/msg/Header'](stamp=types['builtin_interfaces/msg/Time'](sec=0, nanosec=0), frame_id='camera')
        roi = types['sensor_msgs/msg/RegionOfInterest'](x_offset=0, y_offset=0, height=0, width=0, do_rectify=False)
        info = types['sensor_msgs/msg/CameraInfo'](
            header=header, height=480, width=640, distortion_model='plumb_bob', d=np.zeros(5), k=CAMERA.matrix.ravel(),
            r=np.eye(3).ravel(), p=np.zeros(12), binning_x=0, binning_y=0, roi=roi)
        for i, frame in enumerate(_still(renderer, LAYOUT.start, 6)):
            stamp = (i + 1) * 16_666_667
            writer.write(infos, stamp, store.serialize_cdr(info, 'sensor_msgs/msg/CameraInfo'))
            image = types['sensor_msgs/msg/Image'](header=header, height=480, width=640, encoding='bgr8', is_bigendian=0,
                                                    step=640 * 3, data=frame.ravel())
            writer.write(images, stamp, store.serialize_cdr(image, 'sensor_msgs/msg/Image'))
    output = tmp_path / 'vision.yaml'
    assert main(['--template', str(MAZE_VISION), '--output', str(output), '--bag', str(bag), '--frames', '4']) == 0
    assert 'from 4 frames of' in output.read_text() and load_tracker_params(output).objects[0].name == 'marble'
    assert main(['--template', str(MAZE_VISION), '--output', str(output), '--bag', str(bag), '--frames', '20']) == 2
    assert '6 of 20 images' in capsys.readouterr().err


def _nested(flat: dict[str, Any]) -> dict[str, Any]:
    tree: dict[str, Any] = {}
    for key, value in flat.items():
        *parents, leaf = key.split('.')
        place = tree
        for parent in parents:
            place = place.setdefault(parent, {})
        place[leaf] = value
    return tree
