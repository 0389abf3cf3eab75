"""Speed of colour-blob vision: per-frame processing on one core, and latency in the live graph.

    source scripts/env.sh && python benchmarks/vision.py [--live-seconds 60]

1. Processing time per 640x480 frame over a demonstrated game, on one core (median, p99):
   full-frame detection (markers and marble found with no prior), tracking with the shipped
   calibration refresh (20 Hz), and tracking with the calibration refreshed every frame.
2. The simulated cell as separate processes in real time: camera frames published, frames the
   tracker processed (from its diagnostics), and the time from an image's arrival to the arrival
   of /vision/marble for that image at a third process, median and p99.
"""

from __future__ import annotations

import argparse
import dataclasses
import statistics
import time
from pathlib import Path

import cv2
import numpy as np

ROOT = Path(__file__).resolve().parents[1]

from _live_cell import LiveCell  # noqa: E402

from lfo_primitives_ros.maze.layout import load_layout  # noqa: E402
from lfo_sim_bridge.camera import CameraModel  # noqa: E402
from lfo_sim_bridge.maze.play import play_demonstration  # noqa: E402
from lfo_sim_bridge.maze.render import MazeRenderer, RenderParams  # noqa: E402
from lfo_vision.config import load_tracker_params  # noqa: E402
from lfo_vision.lens import Lens  # noqa: E402
from lfo_vision.tracker import BlobTracker  # noqa: E402

LAYOUT = load_layout(ROOT / 'config' / 'maze' / 'layouts' / 'serpentine.yaml')
SHIPPED = load_tracker_params(ROOT / 'config' / 'maze' / 'vision.yaml')


def _summary(times_ms: list[float]) -> str:
    times_ms = sorted(times_ms)
    return f'median {statistics.median(times_ms):.3f} ms, p99 {times_ms[int(0.99 * (len(times_ms) - 1))]:.3f} ms'


def processing() -> None:
    cv2.setNumThreads(1)
    camera = CameraModel()
    frames = play_demonstration(LAYOUT, seed=0).frames
    renderer = MazeRenderer(LAYOUT, camera, RenderParams(), np.random.default_rng(0))
    images = [renderer.render(f.tilt, (f.x, f.y)).copy() for f in frames[:900]]
    stamps = [f.stamp_ns for f in frames[:900]]
    first_sight = []
    for image, stamp in zip(images[::10], stamps[::10], strict=True):
        tracker = BlobTracker(SHIPPED, Lens(camera.matrix))
        first_sight.append(tracker.process(image, stamp).seconds * 1e3)
    print(f'full-frame detection (nothing known):      {_summary(first_sight)}   (goal < 1 ms)')
    for label, period in (('tracking, calibration at 20 Hz (shipped)', None), ('tracking, calibration every frame', 0.0)):
        params = SHIPPED if period is None else dataclasses.replace(SHIPPED, calibration_period_s=period)
        tracker = BlobTracker(params, Lens(camera.matrix))
        times = [tracker.process(image, stamp).seconds * 1e3 for image, stamp in zip(images, stamps, strict=True)]
        print(f'{label + ":":<42} {_summary(times[5:])}   (goal < 0.2 ms)')


def live(seconds: float) -> None:
    from lfo_msgs_py import codecs, topics
    from lfo_msgs_py.ros.endpoints import subscription

    images: dict[int, float] = {}
    estimates: dict[int, float] = {}
    counts: list[dict[str, str]] = []
    with LiveCell(node_name='vision_latency', domain_id=103) as live:
        subscription(live.node, topics.CAMERA_IMAGE,
                     lambda m: images.setdefault(codecs.stamp_from_msg(m.header.stamp), time.monotonic()))
        subscription(live.node, topics.vision_topic('marble'),
                     lambda m: estimates.setdefault(codecs.stamp_from_msg(m.header.stamp), time.monotonic()))
        subscription(live.node, topics.DIAGNOSTICS, lambda a: counts.extend(
            {kv.key: kv.value for kv in s.values} for s in a.status if s.name == 'blob_tracker: tracking'))
        live.spin_until_seen(lambda: bool(estimates))
        images.clear()
        estimates.clear()
        start_counts = len(counts)
        live.spin(seconds)
    window = counts[start_counts:]
    received = int(window[-1]['images_received']) - int(window[0]['images_received'])
    processed = int(window[-1]['images_processed']) - int(window[0]['images_processed'])
    latencies = [(estimates[s] - images[s]) * 1e3 for s in estimates if s in images]
    print(f'live cell, {seconds:g} s: {len(images)} images seen here, tracker received {received} and processed '
          f'{processed} ({received - processed} left unprocessed), {len(estimates)} marble estimates')
    print(f'image arrival -> /vision/marble arrival (a third process): {_summary(latencies)}')


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--live-seconds', type=float, default=60.0, help='0: per-frame processing only')
    args = parser.parse_args()
    processing()
    if args.live_seconds > 0:  # a window of no time has no diagnostics to compare
        live(args.live_seconds)


if __name__ == '__main__':
    main()
