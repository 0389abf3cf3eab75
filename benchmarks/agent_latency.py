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

What is measured is :class:`_live_cell.FramePath`'s: the latency from the arrival of a camera frame
(its ``camera_info``) to the arrival of the tracked object (``/vision/marble`` or ``/vision/puck``) and
of the first command made of it, at this process, and the camera frames lost on the way to the
tracker over the run (``--seconds 600``: ten minutes of the whole cell). This process takes the cell's
niceness, as the driver that takes the command has it (see :class:`_live_cell.LiveCell`).
"""

from __future__ import annotations

import argparse
import sys
import tempfile
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]

from _live_cell import FramePath, LiveCell, load  # noqa: E402

from lfo_msgs_py import topics  # noqa: E402
from lfo_primitives_ros.bindings import load_task  # noqa: E402
from support.primitives import write_observed  # noqa: E402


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
    with tempfile.TemporaryDirectory() as folder:
        cell, sim, nodes = _cell(args.task, args.cell, args.database, Path(folder))
        with LiveCell(node_name='agent_latency', domain_id=104, cell=cell, sim=sim, nodes=nodes) as live:
            path = FramePath(live.node, watched=topics.vision_topic(binding.referee_object), command=binding.command_topic)
            live.spin_until_seen(lambda: len(path.latency) > 10, timeout=300)
            path.clear()
            before = load()
            elapsed = live.spin(args.seconds)
            after = load()
    print(f'live {cell} cell for {elapsed:.0f} s: {len(path.latency)} frames answered by a command '
          f'({len(path.latency) / elapsed:.1f}/s); {before} at the start, {after} at the end; watched at nice {live.niceness}')
    print(path.report(' (goal: median <= 3.5 ms, p99 <= 8 ms)' if args.task == 'maze' else ''))


if __name__ == '__main__':
    sys.exit(main())
