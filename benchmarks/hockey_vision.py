"""The hockey head camera and blob_tracker: render and tracking time, the puck's accuracy, the head's range, DDS rate.

    source scripts/env.sh && python benchmarks/hockey_vision.py [--frames 600] [--play-s 60] [--dds-s 10]

Renders two kinds of scene (lfo_sim_bridge.hockey.vision_check): a scripted one (puck at 1-4 m/s, the
arm sweeping over it, the head panning and tilting) and a played one (HockeyPhysics with the scripted
person shooting at the robot's idle arm, the head following the puck within pan +-0.6, tilt 0.5-1.2
rad), tracks them as config/hockey/vision.yaml configures blob_tracker, and prints times (wall and CPU
of this thread: the machine is shared), the puck's RMS and largest error per half of the table, the
frames without an estimate and those without a table mapping; then the head's pan/tilt range with at
least four markers in view; then how many rendered camera frames per second reach another process
through DDS (640x480 bgr8 at 60 Hz, sensor-data QoS, config/dds/fastdds_profile.xml), with the
publisher rendering the played scene as hockey_sim does.
"""

from __future__ import annotations

import argparse
import itertools
import os
import sys
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]

from image_transport import PROFILE, _publish, _run, _subscriber  # noqa: E402

from lfo_sim_bridge.hockey.vision_check import (  # noqa: E402
    PAN_RANGE,
    TILT_RANGE,
    Accuracy,
    Cell,
    Frame,
    load_cell,
    measure,
    played_frames,
    scripted_frames,
)


def _stats(values: list[float]) -> str:
    return f'median {np.median(values) * 1e3:6.2f} ms  p99 {np.percentile(values, 99) * 1e3:6.2f} ms'


def _cpu(cell: Cell, frames: list[Frame], *, still: bool = False) -> list[float]:
    camera = cell.head_camera()
    times = []
    for frame in frames:
        started = time.thread_time()
        camera.render(frames[0].q if still else frame.q, frame.puck, frame.robot_paddle, frame.person_paddle)
        times.append(time.thread_time() - started)
    return times


def _accuracy_rows(label: str, accuracy: Accuracy) -> None:
    for half in ('robot', 'far'):
        errors = accuracy.errors[half]
        largest = f'{max(errors) * 1e3:9.2f}' if errors else f"{'-':>9s}"
        print(f'{label:9s} {half:6s} {len(errors) + accuracy.missing[half]:7d} {accuracy.rms(half) * 1e3:9.2f} '
              f'{largest} {accuracy.missing[half]:12d}')


def _head_range(cell: Cell) -> None:
    camera = cell.head_camera()
    markers = np.column_stack((np.array(cell.tracker.markers), np.zeros(len(cell.tracker.markers))))
    margin = 15
    print(f'\nmarkers in view (>= {margin} px inside the image) over the play range, pan {PAN_RANGE}, tilt {TILT_RANGE}:')
    fewest = []
    for tilt in np.arange(0.5, 1.31, 0.1):
        counts, ok = [], []
        for pan in np.arange(-1.2, 1.201, 0.02):
            pixels, depth = camera.project(cell.humanoid.configuration({'head_pan': pan, 'head_tilt': tilt}), markers)
            inside = (depth > 0) & (pixels[:, 0] > margin) & (pixels[:, 0] < cell.camera.width - margin) \
                & (pixels[:, 1] > margin) & (pixels[:, 1] < cell.camera.height_px - margin)
            if inside.sum() >= 4:
                ok.append(pan)
            if PAN_RANGE[0] - 1e-9 <= pan <= PAN_RANGE[1] + 1e-9 and TILT_RANGE[0] - 1e-9 <= tilt <= TILT_RANGE[1] + 1e-9:
                counts.append(int(inside.sum()))
        fewest += counts
        span = f'pan {min(ok):+.2f} .. {max(ok):+.2f} with >= 4' if ok else 'never 4'
        print(f'  tilt {tilt:4.2f}: {span}' + (f', fewest in the play range {min(counts)}' if counts else ''))
    print(f'  fewest over the play range: {min(fewest)}')


def _dds(seconds: float) -> None:
    os.environ.setdefault('ROS_DOMAIN_ID', '102')
    os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    result = _run(seconds, PROFILE, script=__file__)
    print(f'\nrendered camera frames through DDS ({PROFILE.name}, {seconds:g} s, publisher renders the played scene):')
    print(f"  sent {result['sent']} ({result['sent'] / seconds:.1f}/s), received {result['received']} "
          f"({result['received'] / seconds:.1f} frames/s), lost {result['lost_percent']:.1f} %, longest gap "
          f"{result['longest_gap_ms']:.1f} ms, latency p50 {result['latency_p50_ms']:.2f} ms "
          f"p99 {result['latency_p99_ms']:.2f} ms")


def _render_played(seconds: float) -> None:
    """The publisher's side of :func:`_dds`: each message a frame rendered from the played scene."""
    cell = load_cell(REPO / 'config' / 'hockey')
    frames = itertools.cycle(list(played_frames(cell, 10.0, seed=3)))
    camera = cell.head_camera()

    def next_frame() -> np.ndarray:
        frame = next(frames)
        return camera.render(frame.q, frame.puck, frame.robot_paddle, frame.person_paddle, frame.time_s)

    print(_publish(seconds, next_frame))


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--frames', type=int, default=600, help='frames of the scripted scene')
    parser.add_argument('--play-s', type=float, default=60.0, help='simulated seconds of play')
    parser.add_argument('--dds-s', type=float, default=10.0, help='seconds of DDS transport (0: skip)')
    parser.add_argument('--seconds', type=float, default=10.0, help=argparse.SUPPRESS)
    parser.add_argument('--role', choices=['subscriber', 'publisher'], help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.role == 'subscriber':
        _subscriber()
        return 0
    if args.role == 'publisher':
        _render_played(args.seconds)
        return 0
    cell = load_cell(REPO / 'config' / 'hockey')
    scripted = list(scripted_frames(cell, args.frames, seed=2))
    started = time.perf_counter()
    played = list(played_frames(cell, args.play_s, seed=1))
    simulated_s = time.perf_counter() - started
    scripted_accuracy = measure(cell, scripted)
    played_accuracy = measure(cell, played)
    print(f'render, head moving, scripted (wall)  {_stats(scripted_accuracy.render_s)}')
    print(f'render, head moving, scripted (CPU)   {_stats(_cpu(cell, scripted))}')
    print(f'render, head still (CPU)              {_stats(_cpu(cell, scripted[:200], still=True))}')
    print(f'render, head following, played (wall) {_stats(played_accuracy.render_s)}')
    print(f'render, head following, played (CPU)  {_stats(_cpu(cell, played))}')
    print(f'tracker, scripted (wall)              {_stats(scripted_accuracy.track_s)}')
    print(f'tracker, played (wall)                {_stats(played_accuracy.track_s)}')
    print(f'\nplayed: {args.play_s:g} s of simulated play ({len(played)} frames with the puck on the table, '
          f'simulated in {simulated_s:.1f} s)')
    print(f"\n{'scene':9s} {'half':6s} {'frames':>7s} {'RMS (mm)':>9s} {'max (mm)':>9s} {'no estimate':>12s}")
    _accuracy_rows('scripted', scripted_accuracy)
    _accuracy_rows('played', played_accuracy)
    for label, accuracy in (('scripted', scripted_accuracy), ('played', played_accuracy)):
        print(f'{label}: frames without a table mapping {accuracy.uncalibrated}, puck out of the image {accuracy.out_of_view}')
    _head_range(cell)
    if args.dds_s > 0:
        _dds(args.dds_s)
    return 0


if __name__ == '__main__':
    sys.exit(main())
