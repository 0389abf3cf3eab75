"""Record the shipped demonstration bags through the live simulated graph.

    source scripts/env.sh && python scripts/record_demonstrations.py [--out bags/maze] [--seeds 1 2 3]

For each seed, the maze cell runs as separate processes (maze_sim with the scripted demonstrator on
the knobs, maze_driver in teleop, blob_tracker, scene_markers) in synchronous time with bag_record
beside it, for one game. Each bag holds what a real cell records while a person plays (/vision/marble,
/maze/joint_states, /maze/knobs, /maze/game_events, and /scene/markers, the layout Foxglove draws the
bag on) plus the demonstrator's intent labels on /sim/demonstrator/intent (simulation only); its
metadata names the scripted demonstrator as origin.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
from pathlib import Path

import yaml

from lfo_msgs_py import topics
from lfo_primitives_ros.bindings import load_task

ROOT = Path(__file__).resolve().parents[1]
TOPICS = [*load_task('maze').demonstration_topics, topics.SIM_INTENT.name]


def record(out: Path, seed: int) -> Path:
    bag = out / f'demo_{seed}'
    if bag.exists():
        sys.exit(f'{bag} exists already; remove it to record it again')
    with tempfile.TemporaryDirectory() as tmp:
        cell = yaml.safe_load((ROOT / 'config' / 'cells' / 'maze_sim.yaml').read_text())
        link = f'{tmp}/board'
        overrides = {
            'maze_sim': {'link_path': link, 'time_mode': 'synchronous', 'seed': seed, 'games': 1,
                         'exit_after_games': True, 'start_delay_s': 2.0},
            # The simulator waits for the driver's every answer; a busy machine pausing it is not a pulled cable.
            'maze_driver': {'port': link, 'link_timeout_s': 10.0},
        }
        for node in cell['nodes']:
            node['parameters'] = {**node.get('parameters', {}), **overrides.get(node['name'], {})}
        cell['cell'] = 'record_demonstration'
        cell['nodes'].append({
            'name': 'bag_record', 'package': 'lfo_primitives_ros', 'executable': 'bag_record', 'required': True,
            'parameters': {'output': str(bag), 'topics': TOPICS, 'origin': 'scripted demonstrator (simulation)',
                           'description': f'lfo_sim_bridge maze demonstrator, layout serpentine, seed {seed}'}})
        path = Path(tmp) / 'record_demonstration.yaml'
        path.write_text(yaml.safe_dump(cell))
        result = subprocess.run(['cell', str(path)], check=False)
        if result.returncode != 0:
            sys.exit(f'recording seed {seed} failed (cell exited with {result.returncode})')
    return bag


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--out', type=Path, default=ROOT / 'bags' / 'maze')
    parser.add_argument('--seeds', type=int, nargs='+', default=[1, 2, 3])
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    for seed in args.seeds:
        print(f'recorded {record(args.out, seed)}')


if __name__ == '__main__':
    main()
