"""``maze_experiment``: games of the maze agent in one process, no ROS graph, far faster than real time.

    ros2-run lfo_sim_bridge maze_experiment --database var/maze/observed.db --games 10 --csv results/agent.csv

The same core objects the graph runs (the simulated cell, the real driver over the board
protocol's bytes, the selector, the executive and the controllers, configured from
``config/maze/agent.yaml``) play seeded games one after another; each game's row is printed as it
ends (time, falls, stuck, 10 s penalties, cost, completed), then the totals, and ``--csv`` keeps
every game. The agent decides from the true marble state (no camera or vision in the loop), so a
game takes about a second. Game ``i`` of a run with ``--seed s`` is simulated with seed ``s + i``.

Exit code 2 with the file named when the database or the parameter file cannot be used, or the database was
built for another layout than ``--layout`` (or records none).
"""

from __future__ import annotations

import argparse
import csv
import dataclasses
import sys
import time
from collections.abc import Sequence
from pathlib import Path
from typing import TextIO

from lfo_msgs_py.config import resolve_config_path
from lfo_primitives_ros.framework.agent import Agent
from lfo_primitives_ros.framework.database import DatabaseError, Environment, PrimitiveDatabase
from lfo_primitives_ros.framework.games import GameRecord, format_table
from lfo_primitives_ros.framework.selection import SelectionError
from lfo_primitives_ros.maze.layout import Layout, LayoutError, load_layout
from lfo_sim_bridge.maze.cell import CellParams
from lfo_sim_bridge.maze.physics import MarbleParams
from lfo_sim_bridge.maze.play import maze_agent, play_agent

__all__ = ['main', 'play_games']

_CSV_FIELDS = ('game', 'seed', 'time_s', 'falls', 'stuck', 'penalties_s', 'cost_s', 'completed', 'wall_s')


def play_games(layout: Layout, agent: Agent, *, games: int, seed: int, cell: CellParams | None = None,
               out: TextIO | None = None) -> list[dict[str, object]]:
    """Play ``games`` games; print each as it ends (to ``out``, standard output by default); the rows."""
    out = out or sys.stdout
    rows = []
    records: list[GameRecord] = []
    for i in range(games):
        game = play_agent(layout, agent.loop, seed=seed + i, cell=cell)
        record = dataclasses.replace(game.record, game=i + 1)  # each game is the first of a fresh cell
        records.append(record)
        print(format_table([record], header=i == 0, total=False) + f'   ({game.wall_s:.1f} s wall)', file=out,
              flush=True)
        rows.append({'game': i + 1, 'seed': seed + i, 'time_s': round(record.time_s, 3), 'falls': record.falls,
                     'stuck': record.stuck, 'penalties_s': record.penalties_s, 'cost_s': round(record.cost_s, 3),
                     'completed': record.completed, 'wall_s': round(game.wall_s, 3)})
    if records:
        print(format_table(records, header=False, rows=False), file=out, flush=True)
    return rows


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog='maze_experiment', description=__doc__.split('\n\n')[0])
    parser.add_argument('--database', type=Path, required=True, help='the primitive database the agent selects from')
    parser.add_argument('--games', type=int, default=10)
    parser.add_argument('--seed', type=int, default=0)
    parser.add_argument('--csv', type=Path, help='write every game to this CSV file')
    parser.add_argument('--layout', default='maze/layouts/serpentine.yaml',
                        help='layout file; a relative path is looked up in the installed config directory')
    parser.add_argument('--agent', default='maze/agent.yaml',
                        help='the agent parameter file (selector and controllers), as the nodes read it')
    parser.add_argument('--dynamics-noise', type=float, default=0.0,
                        help="standard deviation (m/s^2) of random accelerations of the marble, as maze_sim's dynamics_noise")
    args = parser.parse_args(argv)
    if args.games < 1:
        parser.error('--games must be at least 1')
    if not 0.0 <= args.dynamics_noise <= 1.0:
        parser.error('--dynamics-noise must be within [0, 1] m/s^2')
    cell = CellParams(marble=MarbleParams(acceleration_noise=args.dynamics_noise))
    try:
        layout_path = resolve_config_path(args.layout)
        layout = load_layout(layout_path)
        with PrimitiveDatabase(args.database, task='maze', environment=Environment.of_file(layout_path)) as database:
            points = database.snapshot()
        agent = maze_agent(points, layout, resolve_config_path(args.agent))
    except (LayoutError, DatabaseError, SelectionError, OSError, ValueError) as error:
        print(f'maze_experiment: {error}', file=sys.stderr)
        return 2
    started = time.perf_counter()
    rows = play_games(layout, agent, games=args.games, seed=args.seed, cell=cell)
    wall = time.perf_counter() - started
    simulated = sum(float(row['time_s']) for row in rows)
    print(f'{args.games} games, {simulated:.0f} s simulated in {wall:.1f} s ({simulated / wall:.0f}x real time)')
    if args.csv is not None:
        args.csv.parent.mkdir(parents=True, exist_ok=True)
        with args.csv.open('w', newline='') as file:
            writer = csv.DictWriter(file, fieldnames=_CSV_FIELDS)
            writer.writeheader()
            writer.writerows(rows)
        print(f'{args.csv}: {len(rows)} games')
    return 0


if __name__ == '__main__':
    sys.exit(main())
