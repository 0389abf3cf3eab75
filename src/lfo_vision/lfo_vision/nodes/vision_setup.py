"""``vision_setup``: the first step on a new cell: colour ranges measured from its camera, not guessed.

    vision_setup --template config/maze/vision.yaml --output var/maze/vision.yaml
    vision_setup --template config/maze/vision.yaml --output var/maze/vision.yaml --bag bags/maze/setup
    vision_setup --template config/maze/vision.yaml --output var/maze/vision.yaml \\
        --images a.png b.png c.png --camera-calibration config/maze/camera.yaml

Takes a few frames of the still cell, from the live camera (``/camera/image_raw`` and
``/camera/camera_info``, sensor-data QoS, as ``blob_tracker`` takes them), from a bag holding those
topics, or from image files with the camera's calibration file. The template is the cell's vision
parameter file: its geometry (the markers, or the layout file they are read from; the objects and
their sizes) is kept, its colour ranges are ignored. The markers, the objects and the surface's reference colours are found
(:mod:`lfo_vision.colour_setup`), checked on every frame, and written into ``--output`` (the
template with the colours filled in, for ``blob_tracker --ros-args --params-file``), beside a
preview image (``--preview``, by default the output's name with ``.png``) showing what was found.

Objects of the same size are told apart by where they stand: ``--at robot_paddle=-0.5,0`` (surface
metres), or the template's ``<name>.setup_at``. Exit code 0: written; 1: something was not found
(the message says what and what to do); 2: the template, the source or the output cannot be used.
"""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Mapping, Sequence
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

import cv2
import numpy as np
import yaml

from lfo_msgs_py import topics
from lfo_msgs_py.paramfile import node_parameters
from lfo_vision.camera_info import CalibrationError, load_calibration
from lfo_vision.colour_setup import Setup, SetupError, set_up_colours
from lfo_vision.images import image_to_bgr
from lfo_vision.lens import Lens
from lfo_vision.tracker import FrameError

__all__ = ['main']

NODE = 'blob_tracker'
EXIT_NOT_FOUND = 1
EXIT_BAD_INPUT = 2


class SourceError(RuntimeError):
    """Frames that cannot be had from the source asked for."""


def _live_frames(count: int, timeout_s: float, ros_args: Sequence[str]) -> tuple[list[np.ndarray], Lens]:
    """``count`` images from the live camera, after its camera info; SourceError if they do not come in time."""
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.signals import SignalHandlerOptions

    from lfo_msgs_py.ros.endpoints import subscription

    rclpy.init(args=['vision_setup', *ros_args], signal_handler_options=SignalHandlerOptions.NO)
    try:
        node = rclpy.create_node('vision_setup')
        frames: list[np.ndarray] = []
        infos: list[Any] = []
        refused: list[str] = []

        def on_image(msg: Any) -> None:
            if not infos or len(frames) >= count:
                return
            try:
                frames.append(image_to_bgr(msg).copy())
            except FrameError as error:
                refused.append(str(error))

        subscription(node, topics.CAMERA_INFO, infos.append)
        subscription(node, topics.CAMERA_IMAGE, on_image)
        executor = SingleThreadedExecutor()
        executor.add_node(node)
        deadline = time.monotonic() + timeout_s
        while len(frames) < count and time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.1)
        executor.shutdown()
        node.destroy_node()
    finally:
        rclpy.try_shutdown()
    if len(frames) < count:
        heard = (f'{len(frames)} of {count} images' if infos else f'no {topics.CAMERA_INFO.name}')
        why = f' (refused: {refused[0]})' if refused else ''
        raise SourceError(f'{heard} within {timeout_s:g} s{why}: is the camera running and publishing '
                          f'{topics.CAMERA_IMAGE.name} and {topics.CAMERA_INFO.name} on this ROS_DOMAIN_ID?')
    info = infos[-1]
    return frames, Lens(np.array(info.k, dtype=float).reshape(3, 3), list(info.d))


def _bag_frames(path: Path, count: int, start_s: float) -> tuple[list[np.ndarray], Lens]:
    """``count`` images of a bag from ``start_s`` into it, and the camera info recorded with them."""
    from rosbags.rosbag2 import Reader, ReaderError
    from rosbags.typesys import Stores, get_typestore

    typestore = get_typestore(Stores.ROS2_JAZZY)
    names = (topics.CAMERA_IMAGE.name, topics.CAMERA_INFO.name)
    frames: list[np.ndarray] = []
    info: Any = None
    try:
        with Reader(path) as reader:
            missing = [name for name in names if name not in reader.topics]
            if missing:
                raise SourceError(f"{path} has no {', '.join(missing)} (it has {', '.join(sorted(reader.topics))}): "
                                  'record the camera with them')
            connections = [c for c in reader.connections if c.topic in names]
            start = reader.start_time + round(start_s * 1e9)
            for connection, timestamp, data in reader.messages(connections=connections):
                msg = typestore.deserialize_cdr(bytes(data), connection.msgtype)
                if connection.topic == topics.CAMERA_INFO.name:
                    info = msg
                elif timestamp >= start and info is not None:
                    frames.append(image_to_bgr(msg).copy())
                    if len(frames) == count:
                        break
    except (ReaderError, OSError, KeyError, ValueError) as error:
        raise SourceError(f'{path}: cannot be read as a rosbag2 bag ({error})') from None
    except FrameError as error:
        raise SourceError(f'{path}: {error}') from None
    if len(frames) < count:
        raise SourceError(f'{path}: {len(frames)} of {count} images from {start_s:g} s on (with camera info before '
                          'them); ask for fewer (--frames) or start earlier (--start)')
    return frames, Lens(np.array(info.k, dtype=float).reshape(3, 3), list(info.d))


def _image_frames(paths: Sequence[Path], calibration: Path | None) -> tuple[list[np.ndarray], Lens]:
    if calibration is None:
        raise SourceError('--images needs --camera-calibration (the camera\'s calibration file, as the camera node takes)')
    try:
        camera = load_calibration(calibration)
    except CalibrationError as error:
        raise SourceError(str(error)) from None
    frames = []
    for path in paths:
        image = cv2.imread(str(path), cv2.IMREAD_COLOR)
        if image is None:
            raise SourceError(f'{path}: not an image file OpenCV can read')
        if image.shape[:2] != (camera.height, camera.width):
            raise SourceError(f'{path} is {image.shape[1]}x{image.shape[0]}; the calibration {calibration} is for '
                              f'{camera.width}x{camera.height}')
        frames.append(image)
    return frames, Lens(np.array(camera.k).reshape(3, 3), camera.d)


def _position(text: str) -> tuple[str, tuple[float, float]]:
    try:
        name, place = text.split('=', 1)
        x, y = (float(c) for c in place.split(','))
    except ValueError:
        raise argparse.ArgumentTypeError(f'{text!r}: expected NAME=X,Y (surface metres)') from None
    return name, (x, y)


class _FlowLists(yaml.SafeDumper):
    """Lists of numbers on one line, as the shipped vision files write them."""


_FlowLists.add_representer(list, lambda dumper, data: dumper.represent_sequence(
    'tag:yaml.org,2002:seq', data, flow_style=all(not isinstance(v, (list, dict)) for v in data)))


def parameter_file(document: Mapping[str, Any], setup: Setup, *, node: str = NODE) -> dict[str, Any]:
    """The template's document with the values the set-up found in its node's section (nested as the template nests them)."""
    result: dict[str, Any] = yaml.safe_load(yaml.safe_dump(dict(document)))
    section = result.setdefault(node, {}).setdefault('ros__parameters', {})
    template = node_parameters(document, node)
    for key, value in setup.values.items():
        if template.get(key) == value:
            continue
        *parents, leaf = key.split('.')
        place = section
        for parent in parents:
            place = place.setdefault(parent, {})
        place[leaf] = value
    return result


def _write(path: Path, document: Mapping[str, Any], header: str) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(header + yaml.dump(document, Dumper=_FlowLists, sort_keys=False, width=120))


def _summary(setup: Setup) -> str:
    lines = [f'markers: {len(setup.params.markers)} found, colour HSV {setup.marker_colour.low}..{setup.marker_colour.high}']
    lines += [f'{o.name}: at ({o.x:.3f}, {o.y:.3f}) m, {o.area_px:.0f} px (its size: {o.expected_area_px:.0f} px), '
              f'colour HSV {o.colour.low}..{o.colour.high}' for o in setup.objects]
    lines.append(f'reference colours: {len(setup.reference_points)} surface points')
    return '\n'.join(lines)


def main(argv: Sequence[str] | None = None) -> int:
    arguments = list(sys.argv[1:] if argv is None else argv)
    ros_args = arguments[arguments.index('--ros-args'):] if '--ros-args' in arguments else []
    arguments = arguments[:len(arguments) - len(ros_args)]
    parser = argparse.ArgumentParser(prog='vision_setup', description=__doc__.split('\n\n')[0])
    parser.add_argument('--template', type=Path, required=True,
                        help="the cell's vision parameter file (config/<cell>/vision.yaml): geometry kept, colours ignored")
    parser.add_argument('--output', type=Path, required=True, help='the vision parameter file to write')
    parser.add_argument('--preview', type=Path, help='the preview image to write (default: the output with .png)')
    source = parser.add_mutually_exclusive_group()
    source.add_argument('--bag', type=Path, help='read the frames from this rosbag2 bag (mcap or sqlite3)')
    source.add_argument('--images', type=Path, nargs='+', help='read the frames from these image files')
    parser.add_argument('--camera-calibration', type=Path, help='with --images: the camera calibration file')
    parser.add_argument('--frames', type=int, default=10, help='live or --bag: how many frames to take (default 10)')
    parser.add_argument('--start', type=float, default=0.0, help='with --bag: seconds into the bag to start at')
    parser.add_argument('--timeout', type=float, default=30.0, help='live: seconds to wait for the frames (default 30)')
    parser.add_argument('--at', type=_position, action='append', default=[], metavar='NAME=X,Y',
                        help='where an object stands (surface m), to tell apart objects of the same size')
    parser.add_argument('--node', default=NODE, help=f'the template\'s node section (default {NODE})')
    args = parser.parse_args(arguments)
    if args.frames < 1:
        parser.error('--frames must be at least 1')
    try:
        document = yaml.safe_load(args.template.read_text())
    except (OSError, yaml.YAMLError) as error:
        print(f'vision_setup: cannot read the template {args.template}: {error}', file=sys.stderr)
        return EXIT_BAD_INPUT
    template = node_parameters(document if isinstance(document, dict) else {}, args.node)
    if not template:
        print(f"vision_setup: {args.template} has no '{args.node}: ros__parameters:' section", file=sys.stderr)
        return EXIT_BAD_INPUT
    try:
        if args.images:
            frames, lens = _image_frames(args.images, args.camera_calibration)
            where = f'{len(args.images)} image files'
        elif args.bag:
            frames, lens = _bag_frames(args.bag, args.frames, args.start)
            where = f'{args.bag} from {args.start:g} s'
        else:
            frames, lens = _live_frames(args.frames, args.timeout, ros_args)
            where = f'the live camera ({topics.CAMERA_IMAGE.name})'
    except SourceError as error:
        print(f'vision_setup: {error}', file=sys.stderr)
        return EXIT_BAD_INPUT
    try:
        setup = set_up_colours(frames, template=template, lens=lens, at=dict(args.at))
    except SetupError as error:
        print(f'vision_setup: {error}', file=sys.stderr)
        return EXIT_NOT_FOUND
    preview = args.preview or args.output.with_suffix('.png')
    header = (f'# Written by vision_setup on {datetime.now(UTC):%Y-%m-%d %H:%M} UTC from {len(frames)} frames of {where},\n'
              f'# with the geometry of {args.template}. Run it again when the light or the camera changes.\n')
    try:
        _write(args.output, parameter_file(document, setup, node=args.node), header)
        preview.parent.mkdir(parents=True, exist_ok=True)
        if not cv2.imwrite(str(preview), setup.preview):
            raise OSError(f'OpenCV could not write {preview}')
    except OSError as error:
        print(f'vision_setup: {error}', file=sys.stderr)
        return EXIT_BAD_INPUT
    print(_summary(setup))
    print(f'{args.output}: written (every object found once in each of the {len(frames)} frames); preview {preview}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
