"""Record the shipped demonstration bags through the live simulated graph.

    source scripts/env.sh && python scripts/record_demonstrations.py [--task maze] [--out bags/maze] [--seeds 1 2 3]
    source scripts/env.sh && python scripts/record_demonstrations.py --task hockey [--seeds 1 2 3 4 5] [--duration 132]

For each seed, the task's simulated cell (``config/cells/<task>_sim.yaml``) runs as separate processes in
synchronous time with bag_record beside it (started first, stopped last, so nothing played is missed):

- maze: maze_sim with the scripted demonstrator on the knobs, maze_driver in teleop, blob_tracker and
  scene_markers, for one game. The bag holds /vision/marble, /maze/joint_states, /maze/knobs,
  /maze/game_events and /scene/markers (the layout Foxglove draws the bag on).
- hockey: hockey_sim with the scripted person at the far end, arm_driver, blob_tracker and hockey_baseline
  as the robot, for ``--duration`` simulated seconds of play (a game played to time: hockey_sim ends it
  with the final whistle and exits). The bag holds the tracked puck and both paddles (/vision/...), the
  arm's joint states, /hockey/game_events, with its mcap chunks zstd-compressed (ros2 bag play reads them).

Each bag also holds the demonstrator's intent labels on /sim/demonstrator/intent (simulation only); its
metadata names the scripted demonstrator as origin. The graph is the cell file's: a node added there
(the hockey referee, say) is in the recording too. Run it on a ROS_DOMAIN_ID of its own.
"""

from __future__ import annotations

import argparse
import socket
import subprocess
import sys
import tempfile
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import yaml

from lfo_msgs_py import topics
from lfo_primitives_ros.bindings import load_task

ROOT = Path(__file__).resolve().parents[1]
_SLOW_MACHINE = {'link_timeout_s': 10.0}
"""The simulator waits for the driver's every answer; a busy machine pausing it is not a pulled cable."""


@dataclass(frozen=True, kw_only=True)
class Demonstration:
    """How one task's demonstrations are recorded: who plays, what of the cell is changed, how it is stored."""

    origin: str
    seeds: tuple[int, ...]
    compression: str
    overrides: Callable[[str, int, float | None], dict[str, dict]]
    """(temporary folder, seed, duration) -> parameters per node over the cell file's."""
    describe: Callable[[int, float | None], str]
    duration_s: float | None = None
    """Simulated seconds of play per bag by default; None: the task plays one game and ends itself."""


def _maze(tmp: str, seed: int, _duration: float | None) -> dict[str, dict]:
    link = f'{tmp}/board'
    return {'maze_sim': {'link_path': link, 'time_mode': 'synchronous', 'seed': seed, 'games': 1,
                         'exit_after_games': True, 'start_delay_s': 2.0},
            'maze_driver': {'port': link, **_SLOW_MACHINE}}


def _hockey(_tmp: str, seed: int, duration: float | None) -> dict[str, dict]:
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as probe:  # the emulated joint controller's port
        probe.bind(('127.0.0.1', 0))
        address = f'udp://127.0.0.1:{probe.getsockname()[1]}'
    return {'hockey_sim': {'time_mode': 'synchronous', 'seed': seed, 'duration_s': duration, 'controller_address': address,
                           'progress_period_s': 30.0},
            'arm_driver': {'address': address, **_SLOW_MACHINE}}


TASKS = {
    'maze': Demonstration(origin='scripted demonstrator (simulation)', seeds=(1, 2, 3), compression='none', overrides=_maze,
                          describe=lambda seed, _: f'lfo_sim_bridge maze demonstrator, layout serpentine, seed {seed}'),
    'hockey': Demonstration(origin='scripted person (simulation)', seeds=(1, 2, 3, 4, 5), compression='zstd', overrides=_hockey,
                            duration_s=132.0, describe=lambda seed, duration: (
                                f'lfo_sim_bridge hockey person against hockey_baseline, seed {seed}, {duration:g} s of play')),
}


def record(task: str, out: Path, seed: int, duration: float | None) -> Path:
    demonstration = TASKS[task]
    bag = out / f'demo_{seed}'
    if bag.exists():
        sys.exit(f'{bag} exists already; remove it to record it again')
    with tempfile.TemporaryDirectory() as tmp:
        cell = yaml.safe_load((ROOT / 'config' / 'cells' / f'{task}_sim.yaml').read_text())
        overrides = demonstration.overrides(tmp, seed, duration)
        for node in cell['nodes']:
            node['parameters'] = {**node.get('parameters', {}), **overrides.get(node['name'], {})}
        cell['cell'] = 'record_demonstration'
        cell['nodes'].insert(0, {
            'name': 'bag_record', 'package': 'lfo_primitives_ros', 'executable': 'bag_record', 'required': True,
            'parameters': {'output': str(bag), 'topics': [*load_task(task).demonstration_topics, topics.SIM_INTENT.name],
                           'origin': demonstration.origin, 'description': demonstration.describe(seed, duration),
                           'compression': demonstration.compression}})
        path = Path(tmp) / 'record_demonstration.yaml'
        path.write_text(yaml.safe_dump(cell))
        result = subprocess.run(['cell', str(path)], check=False)
        if result.returncode != 0:
            sys.exit(f'recording seed {seed} failed (cell exited with {result.returncode})')
    return bag


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--task', choices=sorted(TASKS), default='maze')
    parser.add_argument('--out', type=Path, help='folder of the bags (default bags/<task>)')
    parser.add_argument('--seeds', type=int, nargs='+', help='one bag per seed (default: maze 1 2 3, hockey 1 to 5)')
    parser.add_argument('--duration', type=float, help='hockey: simulated seconds of play per bag (default 132)')
    args = parser.parse_args()
    demonstration = TASKS[args.task]
    if args.duration is not None and demonstration.duration_s is None:
        parser.error(f'--duration: a {args.task} demonstration is one game, played to its end')
    out = args.out or ROOT / 'bags' / args.task
    out.mkdir(parents=True, exist_ok=True)
    for seed in args.seeds or demonstration.seeds:
        print(f'recorded {record(args.task, out, seed, args.duration or demonstration.duration_s)}')


if __name__ == '__main__':
    main()
