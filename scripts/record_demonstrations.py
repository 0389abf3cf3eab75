"""Record the shipped demonstration bags through the live simulated graph.

    source scripts/env.sh && python scripts/record_demonstrations.py [--task maze] [--out bags/maze] [--seeds 1 2 3]
    source scripts/env.sh && python scripts/record_demonstrations.py --layout maze/layouts/narrow.yaml --out bags/maze_narrow
    source scripts/env.sh && python scripts/record_demonstrations.py --task hockey [--seeds 1 2 3 4 5] [--duration 132]

For each seed, the task's simulated cell (``config/cells/<task>_sim.yaml``) runs as separate processes in
synchronous time with bag_record beside it (started first, stopped last, so nothing played is missed):

- maze: maze_sim with the scripted demonstrator on the knobs, maze_driver in teleop, blob_tracker,
  scene_markers and the referee, for one game on ``--layout`` (every node of the cell given it). Seed k
  plays the layout's k-th demonstration plan (counted round), so the bags differ as a person's games
  do. The bag holds /vision/marble, /maze/joint_states, /maze/knobs, /maze/game_events and
  /scene/markers (the layout Foxglove draws the bag on).
- hockey: hockey_sim with the scripted person at the far end, arm_driver, blob_tracker and hockey_baseline
  as the robot, for ``--duration`` simulated seconds of play (a game played to time: hockey_sim ends it
  with the final whistle and exits). The bag holds the tracked puck and both paddles (/vision/...), the
  arm's joint states, /hockey/game_events, with its mcap chunks zstd-compressed (ros2 bag play reads them).

Each bag also holds the demonstrator's intent labels on /sim/demonstrator/intent (simulation only); its
metadata names the scripted demonstrator as origin. The graph is the cell file's: a node added there
(the hockey referee, say) is in the recording too. Run it on a ROS_DOMAIN_ID of its own.

A take is kept only if its game events say it was played out (a maze game that ended at the goal, a
hockey game that ended with the final whistle) and the bag holds it from its beginning. A busy machine
can make the driver lose its board link, the cell hold and the game be aborted, or bring bag_record up
after the game began; such a take is refused, saying why, and its bag is not kept, so a folder of
demonstrations never holds one. It is recorded again, up to ``--attempts`` takes of the seed (exit 1
after the last). Each bag is written in a temporary folder and moved to ``--out`` once accepted. A maze
game starts only once the recorder, the driver, the tracker and the referee are up (``await_nodes``).
"""

from __future__ import annotations

import argparse
import shutil
import socket
import subprocess
import sys
import tempfile
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

from lfo_msgs_py import envelope, topics
from lfo_msgs_py.config import resolve_config_path
from lfo_msgs_py.values import GameEvent, GameEventKind
from lfo_primitives_ros.bags.store import open_bag, read_messages, string_data
from lfo_primitives_ros.bindings import load_task
from lfo_primitives_ros.maze.layout import DemonstrationPlan, load_layout

ROOT = Path(__file__).resolve().parents[1]
_SLOW_MACHINE = {'link_timeout_s': 10.0}
"""The simulator waits for the driver's every answer; a busy machine pausing it is not a pulled cable."""


@dataclass(frozen=True, kw_only=True)
class Take:
    """One bag to record: where the cell's temporary files go, the seed, how long, on which layout (the maze)."""

    tmp: str
    seed: int
    duration_s: float | None
    layout: str


@dataclass(frozen=True, kw_only=True)
class Demonstration:
    """How one task's demonstrations are recorded: who plays, what of the cell is changed, how it is stored."""

    origin: str
    seeds: tuple[int, ...]
    compression: str
    overrides: Callable[[Take], dict[str, dict[str, Any]]]
    """Parameters per node over the cell file's (``'*'``: for every node)."""
    describe: Callable[[Take], str]
    played_out: Callable[[list[GameEventKind]], bool]
    """Whether a take of these game events was played to its end, and may be kept."""
    end: str
    """What that end is, for the message refusing a take."""
    duration_s: float | None = None
    """Simulated seconds of play per bag by default; None: the task plays one game and ends itself."""


def _plan(take: Take) -> DemonstrationPlan:
    """The layout's plan seed k plays: its k-th, counted round."""
    plans = load_layout(resolve_config_path(take.layout)).demonstrations
    if not plans:
        sys.exit(f'{take.layout} has no demonstration plan for the demonstrator to follow')
    return plans[(take.seed - 1) % len(plans)]


def _maze(take: Take) -> dict[str, dict[str, Any]]:
    link = f'{take.tmp}/board'
    return {'*': {'layout': take.layout},
            'maze_sim': {'link_path': link, 'time_mode': 'synchronous', 'seed': take.seed, 'games': 1,
                         'exit_after_games': True, 'start_delay_s': 5.0, 'demonstration': _plan(take).name},
            'maze_driver': {'port': link, **_SLOW_MACHINE}}


def _describe_maze(take: Take) -> str:
    plan = _plan(take)
    layout = load_layout(resolve_config_path(take.layout))
    return (f"lfo_sim_bridge maze demonstrator, layout {layout.name}, plan '{plan.name}' ({plan.route}), "
            f'seed {take.seed}')


def _hockey(take: Take) -> dict[str, dict[str, Any]]:
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as probe:  # the emulated joint controller's port
        probe.bind(('127.0.0.1', 0))
        address = f'udp://127.0.0.1:{probe.getsockname()[1]}'
    return {'hockey_sim': {'time_mode': 'synchronous', 'seed': take.seed, 'duration_s': take.duration_s,
                           'controller_address': address, 'progress_period_s': 30.0},
            'arm_driver': {'address': address, **_SLOW_MACHINE}}


TASKS = {
    'maze': Demonstration(origin='scripted demonstrator (simulation)', seeds=(1, 2, 3), compression='none', overrides=_maze,
                          describe=_describe_maze, played_out=lambda kinds: kinds[-1:] == [GameEventKind.GOAL],
                          end='end at the goal'),
    'hockey': Demonstration(origin='scripted person (simulation)', seeds=(1, 2, 3, 4, 5), compression='zstd', overrides=_hockey,
                            duration_s=132.0, played_out=lambda kinds: GameEventKind.ENDED in kinds,
                            end='hold a game ended with the final whistle', describe=lambda take: (
                                f'lfo_sim_bridge hockey person against hockey_baseline, seed {take.seed}, '
                                f'{take.duration_s:g} s of play')),
}


def refusal(task: str, events: Sequence[GameEvent]) -> str | None:
    """Why a take of the task whose game events are ``events`` is no demonstration; None if it is one.

    A maze take is one game: it must end at the goal (an aborted game, or one still running when the cell
    stopped, shows what the person did not finish). A hockey take is play to time: a game must have
    ended with the whistle.
    """
    demonstration = TASKS[task]
    kinds = [event.kind for event in events]
    if demonstration.played_out(kinds):
        return None
    return f"the take did not {demonstration.end} (its game events: {', '.join(k.value for k in kinds) or 'none'})"


def late_start(first_ns: int, events: Sequence[GameEvent]) -> str | None:
    """Why a take whose recorder's clock first ran at ``first_ns`` misses its beginning; None if it does not.

    On a busy machine bag_record, though started first, came up after the game had begun: the bag held the
    marble from 1.8 s into the game, and its recognition missed the first two primitives. Messages the
    recorder took before it had the simulated clock are stamped 0 and do not count.
    """
    if events and first_ns > events[0].stamp_ns:
        return (f'the recorder came up {(first_ns - events[0].stamp_ns) / 1e9:.2f} s after the game began '
                '(the bag misses its beginning)')
    return None


def _check(bag: Path, task: str) -> str | None:
    """Why the recorded bag is no demonstration of the task; None if it is one."""
    name = load_task(task).game_events.name
    events, first_ns = [], None
    for message in read_messages(open_bag(bag)):
        if message.topic == name:
            events.append(envelope.decode(string_data(message), GameEvent))
        if message.timestamp_ns > 0 and first_ns is None:
            first_ns = message.timestamp_ns
    return refusal(task, events) or late_start(first_ns or 0, events)


class Refused(Exception):
    """A take that is no demonstration, why in its message; its bag was not kept."""


def record(task: str, out: Path, take: Take) -> Path:
    """One take recorded into ``take.tmp`` and moved to ``out`` if it was played out; :class:`Refused`, saying why, if not."""
    demonstration = TASKS[task]
    bag = out / f'demo_{take.seed}'
    if bag.exists():
        sys.exit(f'{bag} exists already; remove it to record it again')
    cell = yaml.safe_load((ROOT / 'config' / 'cells' / f'{task}_sim.yaml').read_text())
    overrides = demonstration.overrides(take)
    for node in cell['nodes']:
        node['parameters'] = {**node.get('parameters', {}), **overrides.get('*', {}), **overrides.get(node['name'], {})}
        if 'await_nodes' in node['parameters']:
            # The simulator that waits for the cell's nodes before its first game waits for the recorder too. Started
            # 5 s after the simulator alone, the referee and the recorder first received the marble 1.8 s into the
            # game on the 2-core VM: no game judged, 8 of 14 takes refused.
            node['parameters']['await_nodes'] = [*node['parameters']['await_nodes'], 'bag_record']
    cell['cell'] = 'record_demonstration'
    recorded = Path(take.tmp) / bag.name
    cell['nodes'].insert(0, {
        'name': 'bag_record', 'package': 'lfo_primitives_ros', 'executable': 'bag_record', 'required': True,
        'parameters': {'output': str(recorded), 'topics': [*load_task(task).demonstration_topics, topics.SIM_INTENT.name],
                       'origin': demonstration.origin, 'description': demonstration.describe(take),
                       'compression': demonstration.compression}})
    path = Path(take.tmp) / 'record_demonstration.yaml'
    path.write_text(yaml.safe_dump(cell))
    result = subprocess.run(['cell', str(path)], check=False)
    if result.returncode != 0:
        sys.exit(f'recording seed {take.seed} failed (cell exited with {result.returncode}); nothing kept')
    reason = _check(recorded, task)
    if reason is not None:
        raise Refused(f'recording seed {take.seed} refused: {reason}; {bag} not kept')
    shutil.move(recorded, bag)
    return bag


def record_until_kept(task: str, out: Path, *, seed: int, duration_s: float | None, layout: str,
                      attempts: int) -> Path:
    """The seed's take, recorded again after a refusal (a busy machine's, not the person's) up to ``attempts`` times."""
    for attempt in range(1, attempts + 1):
        with tempfile.TemporaryDirectory() as tmp:
            try:
                return record(task, out, Take(tmp=tmp, seed=seed, duration_s=duration_s, layout=layout))
            except Refused as refused:
                why = refused
        if attempt < attempts:
            print(f'{why}; recording it again ({attempt + 1}/{attempts})', flush=True)
    sys.exit(f'{why} (after {attempts} attempt(s))')


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--task', choices=sorted(TASKS), default='maze')
    parser.add_argument('--out', type=Path, help='folder of the bags (default bags/<task>)')
    parser.add_argument('--seeds', type=int, nargs='+', help='one bag per seed (default: maze 1 2 3, hockey 1 to 5)')
    parser.add_argument('--duration', type=float, help='hockey: simulated seconds of play per bag (default 132)')
    parser.add_argument('--layout', default='maze/layouts/serpentine.yaml',
                        help='maze: the layout file (relative: in the installed config directory)')
    parser.add_argument('--attempts', type=int, default=3, choices=range(1, 11), metavar='1..10',
                        help='takes per seed before giving up: a refused one is recorded again (default 3)')
    args = parser.parse_args()
    demonstration = TASKS[args.task]
    if args.duration is not None and demonstration.duration_s is None:
        parser.error(f'--duration: a {args.task} demonstration is one game, played to its end')
    out = args.out or ROOT / 'bags' / args.task
    out.mkdir(parents=True, exist_ok=True)
    for seed in args.seeds or demonstration.seeds:
        bag = record_until_kept(args.task, out, seed=seed, duration_s=args.duration or demonstration.duration_s,
                                layout=args.layout, attempts=args.attempts)
        print(f'recorded {bag}')


if __name__ == '__main__':
    main()
