"""End-to-end latency of the observation-only agent in the live graph: camera frame to tilt command.

    source scripts/env.sh && python benchmarks/agent_latency.py [--seconds 60]

The agent cell runs as processes (sim in real time, driver, vision, selector, controllers), its
database built from the shipped demonstrations. This process watches three topics: the camera's
``camera_info`` (published with each image, same stamp), ``/vision/marble`` (stamped with that
image's stamp) and the tilt commands (unstamped; each answers the newest marble state). For every
command, the latency is its arrival minus the arrival of the camera frame whose marble state it
answered; the image-to-marble part (vision) is printed beside it. Arrival times are this process's
wall clock, so the figures include its own receive delay at both ends.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

from _live_cell import LiveCell  # noqa: E402

from lfo_msgs_py import codecs, topics  # noqa: E402
from lfo_msgs_py.ros.endpoints import subscription  # noqa: E402
from support.primitives import write_observed  # noqa: E402


def _summary(name: str, values_ms: list[float]) -> str:
    if not values_ms:
        return f'{name}: no samples'
    ordered = sorted(values_ms)
    median, p99 = ordered[len(ordered) // 2], ordered[min(len(ordered) - 1, int(len(ordered) * 0.99))]
    return f'{name}: median {median:.2f} ms, p99 {p99:.2f} ms, max {ordered[-1]:.2f} ms over {len(ordered)}'


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--seconds', type=float, default=60.0)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as folder:
        database = Path(folder) / 'observed.db'
        write_observed(database)
        frames: dict[int, float] = {}
        marbles: list[tuple[float, int]] = []
        to_marble: list[float] = []
        latency: list[float] = []

        def on_info(msg) -> None:
            frames[codecs.stamp_from_msg(msg.header.stamp)] = time.monotonic()

        def on_marble(msg) -> None:
            now, stamp = time.monotonic(), codecs.stamp_from_msg(msg.header.stamp)
            marbles.append((now, stamp))
            if stamp in frames:
                to_marble.append((now - frames[stamp]) * 1e3)

        def on_command(msg) -> None:
            if marbles and marbles[-1][1] in frames:
                latency.append((time.monotonic() - frames[marbles[-1][1]]) * 1e3)

        with LiveCell(node_name='agent_latency', domain_id=104, cell='maze_agent', sim={'games': 0},
                      nodes={'primitive_selector': {'database': str(database)}, 'game_report': {'games': 0}}) as live:
            subscription(live.node, topics.CAMERA_INFO, on_info)
            subscription(live.node, topics.vision_topic('marble'), on_marble)
            subscription(live.node, topics.MAZE_TILT_COMMANDS, on_command)
            live.spin_until_seen(lambda: len(latency) > 10, timeout=60)
            latency.clear()
            to_marble.clear()
            elapsed = live.spin(args.seconds)
    print(f'live agent cell for {elapsed:.0f} s: {len(latency)} tilt commands ({len(latency) / elapsed:.1f}/s)')
    print(_summary('camera frame -> /vision/marble', to_marble))
    print(_summary('camera frame -> tilt command (goal: p99 < 5 ms)', latency))


if __name__ == '__main__':
    sys.exit(main())
