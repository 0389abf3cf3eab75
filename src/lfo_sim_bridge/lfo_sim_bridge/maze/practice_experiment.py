"""``maze_practice``: the paper's learning-from-practice experiment (Fig. 6) and its hardware protocol, in one process.

    ros2-run lfo_sim_bridge maze_practice --database var/maze/observed.db --out results/practice

*Fig. 6*: the demonstrations (their times read from their bags), then ``--trials`` trials of 3
consecutive games by the observation-only agent and, on the same seeds, by the practising agent,
which learns from every primitive it runs (:mod:`lfo_primitives_ros.framework.practice`) into its
own copy of the database. *Protocol* (the paper's hardware test): on a fresh copy, 10 consecutive
games observation-only, 30 practice games, then 10 consecutive games of the practised agent (it
goes on learning, as the robot did).

The same core objects the node graph runs (simulated cell, driver over the board protocol's bytes,
selector, executive, controllers and learner, configured from ``config/maze/agent.yaml``) play
seeded games with no ROS; the agent decides from the true marble state. By default the marble gets
random accelerations of 1 m/s^2 (``--dynamics-noise``), a board less perfect than the one the
demonstrations were recorded on, as the paper's robot met a real board. Writes ``games.csv`` (every
game), ``fig6.png`` and ``practice.db`` / ``protocol.db`` (what was learned) into ``--out``, and
prints a summary table. Exit code 2 naming the file when an input cannot be used.
"""

from __future__ import annotations

import argparse
import csv
import dataclasses
import multiprocessing
import os
import sys
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
from pathlib import Path
from queue import Empty, Queue
from typing import TextIO

import numpy as np

from lfo_msgs_py import envelope
from lfo_msgs_py.config import resolve_config_path
from lfo_msgs_py.values import ActivePrimitive, GameEvent
from lfo_primitives_ros.bags.store import BagError, open_bag, read_messages, string_data
from lfo_primitives_ros.framework.agent import Agent
from lfo_primitives_ros.framework.database import DatabaseError, Environment, PrimitiveDatabase
from lfo_primitives_ros.framework.games import GameRecord, GameTally
from lfo_primitives_ros.framework.practice import Learner, ValueSelector
from lfo_primitives_ros.framework.selection import SelectionError
from lfo_primitives_ros.maze.layout import Layout, LayoutError, load_layout
from lfo_sim_bridge.harness import Progress, fresh_copy
from lfo_sim_bridge.maze.cell import CellParams
from lfo_sim_bridge.maze.physics import MarbleParams
from lfo_sim_bridge.maze.play import maze_agent, play_agent

__all__ = ['GameRow', 'Job', 'Phase', 'demonstration_records', 'main', 'play_job', 'play_jobs']

GAMES_PER_TRIAL = 3
_OBSERVATION_PART = 30
_FIELDS = ('experiment', 'agent', 'trial', 'game', 'seed', 'time_s', 'falls', 'stuck', 'cost_s', 'completed', 'points')


@dataclass(frozen=True, kw_only=True)
class GameRow:
    experiment: str
    """``demonstration``, ``fig6`` or ``protocol``."""
    agent: str
    """``person`` (a demonstration), ``observation`` or ``practice``; ``practised`` after the protocol's practice."""
    trial: int
    game: int
    seed: int
    record: GameRecord
    points: int
    """Points in the agent's database after the game."""

    def csv_row(self) -> dict[str, object]:
        r = self.record
        return {'experiment': self.experiment, 'agent': self.agent, 'trial': self.trial, 'game': self.game,
                'seed': self.seed, 'time_s': round(r.time_s, 3), 'falls': r.falls, 'stuck': r.stuck,
                'cost_s': round(r.cost_s, 3), 'completed': r.completed, 'points': self.points}


def demonstration_records(bags: Sequence[Path]) -> list[GameRecord]:
    """Each bag's first finished game, as the task criterion counts it (from its recorded game events)."""
    records = []
    for bag in bags:
        info = open_bag(bag)
        tally = GameTally()
        for message in read_messages(info, topics=['/maze/game_events']):
            if tally.on_event(envelope.decode(string_data(message), GameEvent)) is not None:
                break
        if not tally.records:
            raise BagError(f'{bag} holds no finished game')
        records.append(tally.records[0])
    return records


class Session:
    """An agent playing seeded games, learning into its database when it practises."""

    def __init__(self, agent: Agent, layout: Layout, cell: CellParams, database: PrimitiveDatabase | None) -> None:
        self.agent, self.layout, self.cell = agent, layout, cell
        self.learner = Learner(database, agent.learning) if database is not None else None
        self._offset_ns = 0
        """Each game's simulated clock starts at 0; the learner sees one clock running on, as a cell's."""

    def _watch(self, item: ActivePrimitive | GameEvent) -> None:
        assert self.learner is not None
        item = dataclasses.replace(item, stamp_ns=item.stamp_ns + self._offset_ns)
        self.learner.add(item)
        if self.learner.commit(item.stamp_ns):
            selector = self.agent.executive.selector
            assert isinstance(selector, ValueSelector)
            self.agent.executive.selector = selector.with_points(self.learner.database.snapshot())

    def play(self, seed: int) -> GameRecord:
        game = play_agent(self.layout, self.agent.loop, seed=seed, cell=self.cell,
                          watch=self._watch if self.learner is not None else None)
        self._offset_ns += game.events[-1].stamp_ns + 1_000_000_000
        return game.record

    @property
    def points(self) -> int:
        return len(self.agent.executive.selector.points) if self.agent.executive.selector else 0


@dataclass(frozen=True, kw_only=True)
class Phase:
    agent: str
    games: int
    first_seed: int
    trial: int
    """The trial every game of the phase belongs to; 0: a trial per ``GAMES_PER_TRIAL`` games."""
    first_game: int = 1
    """The number of its first game (a phase of an observation-only agent may be one part of many)."""


@dataclass(frozen=True, kw_only=True)
class Job:
    """One agent's consecutive games: what a worker process plays, independent of every other job."""

    experiment: str
    phases: tuple[Phase, ...]
    database: Path
    learn_into: Path | None
    """A fresh copy of ``database`` the agent practises into; None: observation only."""
    layout: Path
    agent_file: Path
    cell: CellParams

    @property
    def games(self) -> int:
        return sum(phase.games for phase in self.phases)


def play_job(job: Job, report: Callable[[str, float], None]) -> list[GameRow]:
    """Play a job's games in this process; ``report(label, simulated_s)`` after each."""
    layout = load_layout(job.layout)
    with PrimitiveDatabase(job.database, task='maze') as observed:
        points = observed.snapshot()
    agent = maze_agent(points, layout, job.agent_file, practising=job.learn_into is not None)
    database = fresh_copy(job.database, job.learn_into, task='maze') if job.learn_into is not None else None
    session = Session(agent, layout, job.cell, database)
    rows = []
    try:
        for phase in job.phases:
            for i in range(phase.games):
                record = session.play(phase.first_seed + i)
                game = phase.first_game + i
                rows.append(GameRow(experiment=job.experiment, agent=phase.agent,
                                    trial=phase.trial or (game - 1) // GAMES_PER_TRIAL + 1, game=game,
                                    seed=phase.first_seed + i, record=record, points=session.points))
                report(f'{job.experiment} {phase.agent} {i + 1}/{phase.games}', record.time_s)
    finally:
        if database is not None:
            database.close()
    return rows


def _play_reporting(job: Job, queue: Queue) -> list[GameRow]:
    return play_job(job, lambda label, simulated_s: queue.put((label, simulated_s)))


def play_jobs(jobs: Sequence[Job], *, workers: int, progress: Progress) -> list[list[GameRow]]:
    """Every job's rows, in order; with ``workers > 1`` jobs run in that many processes at once."""
    if workers <= 1:
        return [play_job(job, progress.advance) for job in jobs]
    with multiprocessing.Manager() as manager, ProcessPoolExecutor(max_workers=workers) as pool:
        queue = manager.Queue()
        # Longest first, so the workers end together (sorted() keeps the given order among equals).
        order = sorted(range(len(jobs)), key=lambda i: -jobs[i].games)
        futures = {i: pool.submit(_play_reporting, jobs[i], queue) for i in order}
        while not all(future.done() for future in futures.values()) or not queue.empty():
            try:
                progress.advance(*queue.get(timeout=0.2))
            except Empty:
                continue
        return [futures[i].result() for i in range(len(jobs))]


def _trial_means(rows: Sequence[GameRow]) -> list[float]:
    costs = [row.record.cost_s for row in rows]
    return [float(np.mean(costs[i:i + GAMES_PER_TRIAL])) for i in range(0, len(costs), GAMES_PER_TRIAL)]


def _plot(path: Path, demos: Sequence[GameRecord], observation: Sequence[float], practice: Sequence[float]) -> None:
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    figure, axes = plt.subplots(figsize=(8, 4.5), dpi=120)
    trials = np.arange(1, len(practice) + 1)
    average = float(np.mean([d.cost_s for d in demos]))
    axes.plot(np.zeros(len(demos)), [d.cost_s for d in demos], 'ks', label='demonstrations')
    axes.axhline(average, color='k', linestyle='--', linewidth=1, label=f'the demonstrations\' average ({average:.2f} s)')
    axes.axhline(min(d.cost_s for d in demos), color='k', linestyle=':', linewidth=1,
                 label=f'fastest demonstration ({min(d.cost_s for d in demos):.2f} s)')
    axes.plot(trials, observation, 'o-', color='tab:gray', label='observation only')
    axes.plot(trials, practice, 'o-', color='tab:blue', label='learning from practice')
    axes.set_xlabel(f'trial ({GAMES_PER_TRIAL} consecutive games each)')
    axes.set_ylabel('average cost per game (s): time + 10 s per fall or stuck')
    axes.set_title('Marble maze: observation only and learning from practice (cf. the paper, Fig. 6)')
    axes.set_xlim(-0.5, len(practice) + 0.5)
    axes.grid(alpha=0.3)
    axes.legend(fontsize=8)
    figure.tight_layout()
    figure.savefig(path)
    plt.close(figure)


def _summary(demos: Sequence[GameRecord], fig6: dict[str, Sequence[GameRow]], protocol: Sequence[GameRow]) -> str:
    average = float(np.mean([d.cost_s for d in demos]))
    fastest = min(d.cost_s for d in demos)
    lines = [f'demonstrations: {", ".join(f"{d.cost_s:.2f}" for d in demos)} s; average {average:.2f} s, '
             f'fastest {fastest:.2f} s',
             '',
             f'{"Fig. 6 (3-game average cost, s)":<26} {"trial 1":>8} {"best":>6} {"last":>6} {"last 10":>8}'
             f' {"reaches average":>16} {"reaches fastest":>16} {"falls, last 10 games":>21}']
    for agent, rows in fig6.items():
        means = _trial_means(rows)
        at = [next((f'trial {i + 1}' for i, m in enumerate(means) if m <= level), 'never') for level in (average, fastest)]
        lines.append(f'{agent:<26} {means[0]:8.2f} {min(means):6.2f} {means[-1]:6.2f} {np.mean(means[-10:]):8.2f}'
                     f' {at[0]:>16} {at[1]:>16} {sum(row.record.falls for row in rows[-10:]):21d}')
    lines += ['', f'{"protocol":<34} {"games":>6} {"completed":>10} {"falls":>6} {"stuck":>6} {"mean time (s)":>14}'
              f' {"mean cost (s)":>14}']
    for agent in ('observation', 'practice', 'practised'):
        rows = [row.record for row in protocol if row.agent == agent]
        if rows:
            lines.append(f'{agent:<34} {len(rows):6d} {sum(r.completed for r in rows):10d} {sum(r.falls for r in rows):6d}'
                         f' {sum(r.stuck for r in rows):6d} {np.mean([r.time_s for r in rows]):14.2f}'
                         f' {np.mean([r.cost_s for r in rows]):14.2f}')
    return '\n'.join(lines)


def run(*, database: Path, out_dir: Path, layout: Path, agent_file: Path, demos: Sequence[GameRecord], trials: int,
        seed: int, cell: CellParams, protocol_games: tuple[int, int, int], workers: int, out: TextIO,
        progress: TextIO) -> list[GameRow]:
    """Both experiments; every game's row (also written to ``games.csv``)."""
    out_dir.mkdir(parents=True, exist_ok=True)
    with PrimitiveDatabase(database, task='maze') as observed:  # a version 1 file is brought up to date once, here
        observed.snapshot()
    before, practice_n, after = protocol_games
    fig6_games, protocol_seed = trials * GAMES_PER_TRIAL, seed + trials * GAMES_PER_TRIAL

    def job(experiment: str, learn_into: str | None, *phases: Phase) -> Job:
        return Job(experiment=experiment, phases=phases, database=database,
                   learn_into=out_dir / learn_into if learn_into else None, layout=layout, agent_file=agent_file,
                   cell=cell)

    # The observation-only agent learns nothing, so its games are independent: split into parts that
    # keep the workers busy while the practising agents play their long sequences.
    parts = range(0, fig6_games, _OBSERVATION_PART)
    jobs = [job('fig6', 'practice.db', Phase(agent='practice', games=fig6_games, first_seed=seed, trial=0)),
            job('protocol', 'protocol.db',
                Phase(agent='practice', games=practice_n, first_seed=protocol_seed + before, trial=2),
                Phase(agent='practised', games=after, first_seed=protocol_seed + before + practice_n, trial=3)),
            job('protocol', None, Phase(agent='observation', games=before, first_seed=protocol_seed, trial=1)),
            *(job('fig6', None, Phase(agent='observation', games=min(_OBSERVATION_PART, fig6_games - start),
                                      first_seed=seed + start, trial=0, first_game=start + 1)) for start in parts)]
    progress_bar = Progress(sum(j.games for j in jobs), progress)
    practice, practising, protocol_observation, *observation_parts = play_jobs(jobs, workers=workers,
                                                                               progress=progress_bar)
    observation = [row for rows in observation_parts for row in rows]
    protocol = protocol_observation + practising
    rows = [GameRow(experiment='demonstration', agent='person', trial=0, game=i + 1, seed=-1, record=d, points=0)
            for i, d in enumerate(demos)] + observation + practice + protocol

    with (out_dir / 'games.csv').open('w', newline='') as file:
        writer = csv.DictWriter(file, fieldnames=_FIELDS)
        writer.writeheader()
        writer.writerows(row.csv_row() for row in rows)
    fig6 = {'observation only': observation, 'learning from practice': practice}
    _plot(out_dir / 'fig6.png', demos, _trial_means(observation), _trial_means(practice))
    print(_summary(demos, fig6, protocol), file=out)
    print(f'\n{out_dir / "games.csv"}: {len(rows)} games; {out_dir / "fig6.png"}; what was learned: '
          f'{out_dir / "practice.db"}, {out_dir / "protocol.db"}', file=out, flush=True)
    return rows


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog='maze_practice', description=__doc__.split('\n\n')[0])
    parser.add_argument('--database', type=Path, required=True,
                        help='the observed primitive database (only read: the agents learn into copies)')
    parser.add_argument('--out', type=Path, default=Path('results/practice'), help='folder for the CSV, plot and databases')
    parser.add_argument('--bags', type=Path, nargs='+', help='the demonstrations the database was built from '
                        '(for their times); default: the bags the database names')
    parser.add_argument('--trials', type=int, default=30, help=f'Fig. 6 trials of {GAMES_PER_TRIAL} games per agent')
    parser.add_argument('--protocol', type=int, nargs=3, default=(10, 30, 10), metavar=('BEFORE', 'PRACTICE', 'AFTER'),
                        help='games of the hardware protocol: observation only, practice, then practised')
    parser.add_argument('--seed', type=int, default=0, help='game i of an agent uses seed + i')
    parser.add_argument('--dynamics-noise', type=float, default=1.0,
                        help="standard deviation (m/s^2) of random accelerations of the marble, as maze_sim's dynamics_noise")
    parser.add_argument('--layout', default='maze/layouts/serpentine.yaml',
                        help='layout file; a relative path is looked up in the installed config directory')
    parser.add_argument('--agent', default='maze/agent.yaml', help='the agent parameter file the nodes read')
    parser.add_argument('--workers', type=int, default=os.cpu_count() or 1,
                        help='processes playing the four independent sequences of games at once (results do not change)')
    args = parser.parse_args(argv)
    if args.trials < 1 or min(args.protocol) < 0:
        parser.error('--trials must be at least 1 and --protocol counts non-negative')
    if not 0.0 <= args.dynamics_noise <= 2.0:
        parser.error('--dynamics-noise must be within [0, 2] m/s^2')
    try:
        layout = resolve_config_path(args.layout)
        load_layout(layout)  # a bad layout is named here, not in a worker, as is a database built for another
        with PrimitiveDatabase(args.database, task='maze', environment=Environment.of_file(layout)) as database:
            sources = database.sources(origin='observed')
        bags = args.bags or [Path(source) for source in sources]
        demos = demonstration_records(bags)
        run(database=args.database, out_dir=args.out, layout=layout, agent_file=resolve_config_path(args.agent),
                   demos=demos, trials=args.trials, seed=args.seed,
                   cell=CellParams(marble=MarbleParams(acceleration_noise=args.dynamics_noise)),
                   protocol_games=tuple(args.protocol), workers=args.workers, out=sys.stdout, progress=sys.stderr)
    except (LayoutError, DatabaseError, SelectionError, BagError, envelope.EncodingError, OSError, ValueError) as error:
        print(f'maze_practice: {error}', file=sys.stderr)
        return 2
    return 0


if __name__ == '__main__':
    sys.exit(main())
