"""End-to-end latency of a player in the live graph: camera frame to the command it made of it.

    source scripts/env.sh && python benchmarks/agent_latency.py [--seconds 60]
    source scripts/env.sh && python benchmarks/agent_latency.py --task hockey [--cell hockey_agent] [--seconds 120]

The maze: the observation-only agent cell as processes (sim in real time, driver, vision, selector,
controllers), its database the test support's observed one; the command is the tilt command. Air
hockey: a hockey cell as processes (by default ``hockey_sim``, the hand-written baseline playing;
``--cell hockey_agent`` for the agent, with ``--database``), in synchronous time as the cell is run on
this machine: the simulator sends the next camera frame only once the plan made of the last one has
come, so no frame waits in a queue and what is measured is the path itself (head camera image ->
blob_tracker -> player -> ``/hockey/paddle_trajectory``, the arm command ``arm_driver`` follows).

This process watches the camera's ``camera_info`` (published with each image, same stamp), the
tracked object (``/vision/marble`` or ``/vision/puck``, stamped with that image's stamp) and the
task's command topic. For every command, the latency is its arrival minus the arrival of the camera
frame whose object state it answered (the newest one received before it); the image-to-object part
(vision) is printed beside it. Arrival times are this process's wall clock, so the figures include its
own receive delay at both ends.

It also counts the camera frames lost on the way to the tracker: blob_tracker's diagnostics give the
images it received and the newest one's stamp, so over the run the frames the camera published are
the stamps' span over the frame period (the smallest step between camera_info stamps seen here), and
the lost ones those not received (``--seconds 600``: ten minutes of the whole cell).
"""

from __future__ import annotations

import argparse
import itertools
import os
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]

from _live_cell import LiveCell  # noqa: E402

from lfo_msgs_py import codecs, topics  # noqa: E402
from lfo_msgs_py.ros.endpoints import subscription  # noqa: E402
from lfo_primitives_ros.bindings import load_task  # noqa: E402
from support.primitives import write_observed  # noqa: E402


def _summary(name: str, values_ms: list[float]) -> str:
    if not values_ms:
        return f'{name}: no samples'
    ordered = sorted(values_ms)
    median, p99 = ordered[len(ordered) // 2], ordered[min(len(ordered) - 1, int(len(ordered) * 0.99))]
    return f'{name}: median {median:.2f} ms, p99 {p99:.2f} ms, max {ordered[-1]:.2f} ms over {len(ordered)}'


def _frames_lost(counts: list[tuple[int, int]], info_stamps: list[int]) -> str:
    """The tracker's images over the run against the frames the camera published in that time, from its diagnostics."""
    steps = [b - a for a, b in itertools.pairwise(sorted(set(info_stamps))) if b > a]
    if len(counts) < 2 or not steps:
        return 'camera frames -> blob_tracker: too few diagnostics to count'
    (received_a, stamp_a), (received_b, stamp_b) = counts[0], counts[-1]
    published, received = round((stamp_b - stamp_a) / min(steps)), received_b - received_a
    lost = published - received
    return (f'camera frames -> blob_tracker: {published} published, {received} received, {lost} lost '
            f'({lost / published * 1e4:.1f} in 10,000; goal: at most 1)')


def _cell(task: str, cell: str | None, database: Path | None, folder: Path) -> tuple[str, dict[str, Any], dict[str, Any]]:
    """The cell to run, its simulator's overrides and its nodes'."""
    if task == 'maze':
        if database is None:
            database = folder / 'observed.db'
            write_observed(database)
        return cell or 'maze_agent', {'games': 0}, {'primitive_selector': {'database': str(database)},
                                                   'game_report': {'games': 0}}
    sim = {'time_mode': 'synchronous', 'sync_stall_s': 5.0, 'progress_period_s': 0.0}
    nodes: dict[str, Any] = {'arm_driver': {'link_timeout_s': 10.0}}
    if cell == 'hockey_agent':
        agent = {'primitive_selector': {'database': str(database)}, 'primitive_controllers': {'database': str(database)}}
        nodes |= {'game_report': {'games': 0}, **(agent if database else {})}
    return cell or 'hockey_sim', sim, nodes


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--task', choices=('maze', 'hockey'), default='maze')
    parser.add_argument('--cell', help='the cell to run (maze: maze_agent; hockey: hockey_sim, or hockey_agent)')
    parser.add_argument('--database', type=Path, help="the agent's primitive database (default: the maze's test one)")
    parser.add_argument('--seconds', type=float, default=60.0, help='wall seconds to measure for')
    args = parser.parse_args()
    binding = load_task(args.task)
    watched = topics.vision_topic(binding.referee_object)
    with tempfile.TemporaryDirectory() as folder:
        cell, sim, nodes = _cell(args.task, args.cell, args.database, Path(folder))
        frames: dict[int, float] = {}
        tracker_counts: list[tuple[int, int]] = []  # (images received, newest image's stamp) at each diagnostics
        seen: list[tuple[float, int]] = []
        to_object: list[float] = []
        latency: list[float] = []

        def on_info(msg) -> None:
            frames[codecs.stamp_from_msg(msg.header.stamp)] = time.monotonic()

        def on_object(msg) -> None:
            now, stamp = time.monotonic(), codecs.stamp_from_msg(msg.header.stamp)
            seen.append((now, stamp))
            if stamp in frames:
                to_object.append((now - frames[stamp]) * 1e3)

        def on_diagnostics(array) -> None:
            for status in array.status:
                values = {kv.key: kv.value for kv in status.values}
                if status.name == 'blob_tracker: tracking' and int(values.get('last_image_stamp_ns', 0)):
                    tracker_counts.append((int(values['images_received']), int(values['last_image_stamp_ns'])))

        answered = -1

        def on_command(msg) -> None:
            nonlocal answered
            if seen and seen[-1][1] in frames and seen[-1][1] != answered:  # the first command made of a frame
                answered = seen[-1][1]
                latency.append((time.monotonic() - frames[answered]) * 1e3)

        with LiveCell(node_name='agent_latency', domain_id=104, cell=cell, sim=sim, nodes=nodes) as live:
            subscription(live.node, topics.CAMERA_INFO, on_info)
            subscription(live.node, watched, on_object)
            subscription(live.node, binding.command_topic, on_command)
            subscription(live.node, topics.DIAGNOSTICS, on_diagnostics)
            live.spin_until_seen(lambda: len(latency) > 10, timeout=300)
            latency.clear()
            to_object.clear()
            tracker_counts.clear()
            load_before = os.getloadavg()[0]
            elapsed = live.spin(args.seconds)
            load_after = os.getloadavg()[0]
    print(f'live {cell} cell for {elapsed:.0f} s: {len(latency)} frames answered by a command ({len(latency) / elapsed:.1f}/s); '
          f'load average {load_before:.2f} at the start, {load_after:.2f} at the end ({os.cpu_count()} cores)')
    print(_summary(f'camera frame -> {watched.name}', to_object))
    goal = ' (goal: median <= 3.5 ms, p99 <= 8 ms)' if args.task == 'maze' else ''
    print(_summary(f'camera frame -> {binding.command_topic.name}{goal}', latency))
    print(_frames_lost(tracker_counts, list(frames)))


if __name__ == '__main__':
    sys.exit(main())
