"""The hockey head camera and blob_tracker: render and tracking time per frame, the puck's accuracy, the head's limits.

    source scripts/env.sh && python benchmarks/hockey_vision.py [--frames 600]

Renders a scripted scene (lfo_sim_bridge.hockey.vision_check: puck at 1-4 m/s, the arm sweeping over
it, the head panning and tilting), tracks it as config/hockey/vision.yaml configures blob_tracker, and
prints times (wall and CPU of this thread: the machine is shared), the RMS error per half and the
frames without an estimate; then the head's pan/tilt range in which at least four markers are in view.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]

from lfo_sim_bridge.hockey.vision_check import load_cell, measure, scripted_frames  # noqa: E402


def _stats(values: list[float]) -> str:
    return f'median {np.median(values) * 1e3:6.2f} ms  p99 {np.percentile(values, 99) * 1e3:6.2f} ms'


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--frames', type=int, default=600)
    args = parser.parse_args()
    cell = load_cell(REPO / 'config' / 'hockey')
    frames = list(scripted_frames(cell, args.frames, seed=2))
    accuracy = measure(cell, frames)
    camera = cell.head_camera()
    cpu = []
    for frame in frames:
        started = time.thread_time()
        camera.render(frame.q, frame.puck, frame.robot_paddle, frame.person_paddle)
        cpu.append(time.thread_time() - started)
    still = []
    for frame in frames[:200]:
        started = time.thread_time()
        camera.render(frames[0].q, frame.puck, frame.robot_paddle, frame.person_paddle)
        still.append(time.thread_time() - started)
    print(f'render, head moving (wall)   {_stats(accuracy.render_s)}')
    print(f'render, head moving (CPU)    {_stats(cpu)}')
    print(f'render, head still (CPU)     {_stats(still)}')
    print(f'tracker (wall)               {_stats(accuracy.track_s)}')
    print(f"\n{'half':8s} {'frames':>7s} {'RMS (mm)':>9s} {'max (mm)':>9s} {'no estimate':>12s}")
    for half in ('robot', 'far'):
        errors = accuracy.errors[half]
        print(f'{half:8s} {len(errors) + accuracy.missing[half]:7d} {accuracy.rms(half) * 1e3:9.2f} '
              f'{max(errors) * 1e3:9.2f} {accuracy.missing[half]:12d}')
    print(f'frames without a table mapping: {accuracy.uncalibrated}')
    markers = np.column_stack((np.array(cell.tracker.markers), np.zeros(len(cell.tracker.markers))))
    margin = 15
    print('\nhead pan range (rad) with >= 4 markers in view, per tilt:')
    for tilt in np.arange(0.5, 1.31, 0.1):
        ok = []
        for pan in np.arange(-1.2, 1.201, 0.02):
            q = cell.humanoid.configuration({'head_pan': pan, 'head_tilt': tilt})
            pixels, depth = camera.project(q, markers)
            inside = (depth > 0) & (pixels[:, 0] > margin) & (pixels[:, 0] < cell.camera.width - margin) \
                & (pixels[:, 1] > margin) & (pixels[:, 1] < cell.camera.height_px - margin)
            if inside.sum() >= 4:
                ok.append(pan)
        print(f'  tilt {tilt:4.2f}: ' + (f'pan {min(ok):+.2f} .. {max(ok):+.2f}' if ok else 'none'))
    return 0


if __name__ == '__main__':
    sys.exit(main())
