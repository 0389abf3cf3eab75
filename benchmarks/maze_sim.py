"""Speed of the simulated maze cell: physics, rendering, and camera frames delivered through DDS.

    source scripts/env.sh && python benchmarks/maze_sim.py [--dds-seconds 60]

1. Physics without rendering, as a multiple of real time: the marble alone, replaying the board
   tilts of a demonstrated game; and the whole cell in one process (board, marble, referee, the
   real driver over the protocol's bytes, the demonstrator on the knobs).
2. Render time of one 640x480 frame on one core (median, p99).
3. The maze cell started as separate processes (`cell`), in real time: camera frames received by
   another process per second over the run, and frames lost (their sim-time stamps skipped).
"""

from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path

import cv2
import numpy as np

ROOT = Path(__file__).resolve().parents[1]

from _live_cell import LiveCell  # noqa: E402

from lfo_primitives_ros.maze.layout import load_layout  # noqa: E402
from lfo_sim_bridge.camera import CameraModel  # noqa: E402
from lfo_sim_bridge.maze.physics import MarbleParams, MarblePhysics  # noqa: E402
from lfo_sim_bridge.maze.play import CameraFrame, play_demonstration  # noqa: E402
from lfo_sim_bridge.maze.render import MazeRenderer, RenderParams  # noqa: E402

LAYOUT = load_layout(ROOT / 'config' / 'maze' / 'layouts' / 'serpentine.yaml')


def physics_only(frames: list[CameraFrame]) -> float:
    """Replay the game's board tilts through the marble alone: 20 steps per 60 Hz frame."""
    physics = MarblePhysics(LAYOUT, MarbleParams())
    previous = frames[0].tilt
    wall = time.perf_counter()
    for frame in frames:
        physics.advance(previous, frame.tilt, 20)
        previous = frame.tilt
    return len(frames) / 60 / (time.perf_counter() - wall)


def render_times(frames: int = 600) -> list[float]:
    cv2.setNumThreads(1)
    renderer = MazeRenderer(LAYOUT, CameraModel(), RenderParams(), np.random.default_rng(0))
    times = []
    for i in range(frames):
        tilt = (0.03 * np.sin(i / 40), 0.02 * np.cos(i / 55))
        start = time.perf_counter()
        renderer.render(tilt, (0.1 * np.sin(i / 30), 0.05))
        times.append((time.perf_counter() - start) * 1e3)
    return sorted(times)


def dds_delivery(seconds: float) -> dict[str, float]:
    from lfo_msgs_py import codecs, topics
    from lfo_msgs_py.ros.endpoints import subscription

    stamps: list[int] = []
    with LiveCell(node_name='frame_counter', domain_id=102) as live:
        subscription(live.node, topics.CAMERA_IMAGE, lambda m: stamps.append(codecs.stamp_from_msg(m.header.stamp)))
        live.spin_until_seen(lambda: bool(stamps))
        stamps.clear()
        elapsed = live.spin(seconds)
    period = round(1e9 / 60)
    expected = round((stamps[-1] - stamps[0]) / period) + 1 if stamps else 0
    return {'received': len(stamps), 'per_second': len(stamps) / elapsed,
            'lost': expected - len(set(stamps)), 'expected': expected}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--dds-seconds', type=float, default=60.0)
    args = parser.parse_args()

    game = play_demonstration(LAYOUT, seed=0)
    game_s, wall_s = game.duration_s, game.wall_s
    physics_speed = physics_only(game.frames)
    print(f'demonstrated game: {game_s:.2f} s of play')
    print(f'  marble physics alone (1200 Hz steps):             {physics_speed:7.0f}x real time (goal >= 200x)')
    print(f'  whole cell + driver + demonstrator, one process:  {game_s / wall_s:7.0f}x real time')
    times = render_times()
    print(f'render 640x480 bgr8, one core: median {statistics.median(times):.2f} ms, '
          f'p99 {times[int(0.99 * (len(times) - 1))]:.2f} ms (goal < 2 ms)')
    print(f'camera frames through DDS to another process, real time, {args.dds_seconds:g} s ...', flush=True)
    dds = dds_delivery(args.dds_seconds)
    print(f"  {dds['received']} frames, {dds['per_second']:.2f} per second, "
          f"{dds['lost']} lost of {dds['expected']} published (goal: 60 per second, none lost)")


if __name__ == '__main__':
    main()
