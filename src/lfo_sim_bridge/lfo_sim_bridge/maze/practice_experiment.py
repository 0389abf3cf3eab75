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
from lfo_sim_bridge.maze.play import maze_agent, play_agent
from lfo_sim_bridge.maze.variant import NOMINAL, BoardVariant, VariantError, load_variant
from lfo_sim_bridge.statistics import Interval, mean_interval

__all__ = ['GameRow', 'Job', 'Phase', 'demonstration_records', 'main', 'play_job', 'play_jobs']

GAMES_PER_TRIAL = 3
_OBSERVATION_PART = 30
_REPLICATE_SEEDS = 10_000
"""Fig. 6's run r plays games from seed + r * this: the runs' boards never overlap."""
_WINDOW = 10
"""Trials compared at either end of the learning curve (1-10 against 21-30 of 30)."""
_FIELDS = ('experiment', 'variant', 'replicate', 'agent', 'trial', 'game', 'seed', 'time_s', 'falls', 'stuck', 'cost_s',
           'completed', 'points')
_PHASES = ('observation', 'practice', 'practised')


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
    variant: str = NOMINAL.name
    """The board variant it was played on."""
    replicate: int = 0
    """Which of Fig. 6's independent runs (seeds) it belongs to."""

    def csv_row(self) -> dict[str, object]:
        r = self.record
        return {'experiment': self.experiment, 'variant': self.variant, 'replicate': self.replicate,
                'agent': self.agent, 'trial': self.trial, 'game': self.game,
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
    variant: str = NOMINAL.name
    """The name of the board variant ``cell`` is (for the rows)."""
    replicate: int = 0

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
                                    seed=phase.first_seed + i, record=record, points=session.points,
                                    variant=job.variant, replicate=job.replicate))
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


@dataclass(frozen=True, kw_only=True)
class Curve:
    """One agent's Fig. 6 over independent runs: per run its trials' mean costs."""

    agent: str
    runs: tuple[tuple[float, ...], ...]

    @classmethod
    def of(cls, agent: str, rows: Sequence[GameRow]) -> Curve:
        replicates = sorted({row.replicate for row in rows})
        return cls(agent=agent, runs=tuple(tuple(_trial_means([r for r in rows if r.replicate == k]))
                                           for k in replicates))

    @property
    def trials(self) -> int:
        return len(self.runs[0])

    def trial(self, i: int) -> Interval:
        """Trial ``i`` (from 0): the mean over the runs and its 95 % interval."""
        return mean_interval([run[i] for run in self.runs])

    @property
    def window(self) -> int:
        """Trials averaged at either end: 10 of 30, fewer in a shorter experiment."""
        return max(1, min(_WINDOW, self.trials // 3))

    def first(self) -> Interval:
        return mean_interval([float(np.mean(run[:self.window])) for run in self.runs])

    def last(self) -> Interval:
        return mean_interval([float(np.mean(run[-self.window:])) for run in self.runs])

    def change(self) -> Interval:
        """The last trials' mean minus the first trials', run by run: below zero with an interval excluding
        zero is a curve that goes down by more than the runs' spread."""
        return mean_interval([float(np.mean(run[-self.window:]) - np.mean(run[:self.window])) for run in self.runs])


def _plot(path: Path, demos: Sequence[GameRecord], curves: Sequence[Curve], board: str) -> None:
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    figure, axes = plt.subplots(figsize=(8, 5), dpi=120)
    average = float(np.mean([d.cost_s for d in demos]))
    axes.plot(np.zeros(len(demos)), [d.cost_s for d in demos], 'ks', label='demonstrations')
    axes.axhline(average, color='k', linestyle='--', linewidth=1, label=f'the demonstrations\' average ({average:.2f} s)')
    axes.axhline(min(d.cost_s for d in demos), color='k', linestyle=':', linewidth=1,
                 label=f'fastest demonstration ({min(d.cost_s for d in demos):.2f} s)')
    for curve, colour, label in zip(curves, ('tab:gray', 'tab:blue'), ('observation only', 'learning from practice'),
                                    strict=True):
        trials = np.arange(1, curve.trials + 1)
        intervals = [curve.trial(i) for i in range(curve.trials)]
        axes.plot(trials, [t.mean for t in intervals], 'o-', color=colour, markersize=3,
                  label=f'{label} (mean of {len(curve.runs)} runs)')
        if len(curve.runs) > 1:
            axes.fill_between(trials, [t.low for t in intervals], [t.high for t in intervals], color=colour, alpha=0.2,
                              label='95 % interval')
    axes.set_xlabel(f'trial ({GAMES_PER_TRIAL} consecutive games each)')
    axes.set_ylabel('average cost per game (s): time + 10 s per fall or stuck')
    axes.set_title(f"Marble maze, board '{board}': observation only and learning from practice (cf. the paper, Fig. 6)",
                   fontsize=9)
    axes.set_xlim(-0.5, curves[0].trials + 0.5)
    axes.grid(alpha=0.3)
    axes.legend(fontsize=7, loc='upper center', bbox_to_anchor=(0.5, -0.13), ncols=3, frameon=False)  # off the curves
    figure.tight_layout()
    figure.savefig(path)
    plt.close(figure)


def _write_csv(path: Path, fields: Sequence[str], rows: Sequence[dict[str, object]]) -> None:
    with path.open('w', newline='') as file:
        writer = csv.DictWriter(file, fieldnames=fields)
        writer.writeheader()
        writer.writerows(rows)


def _fig6_rows(curves: Sequence[Curve]) -> list[dict[str, object]]:
    """Fig. 6 as a table: per agent and trial the mean 3-game cost over the runs and its 95 % interval."""
    rows = []
    for curve in curves:
        for i in range(curve.trials):
            t = curve.trial(i)
            rows.append({'agent': curve.agent, 'trial': i + 1, 'runs': t.n, 'mean_cost_s': round(t.mean, 3),
                         'ci95_low_s': round(t.low, 3), 'ci95_high_s': round(t.high, 3)})
    return rows


def _longest_without_fall(records: Sequence[GameRecord]) -> int:
    """The most consecutive games without a fall (the paper's "10 in a row without falling")."""
    longest = run = 0
    for record in records:
        run = 0 if record.falls else run + 1
        longest = max(longest, run)
    return longest


def _protocol_rows(protocol: Sequence[GameRow], variants: Sequence[str]) -> list[dict[str, object]]:
    rows = []
    for variant in variants:
        for phase in _PHASES:
            records = [row.record for row in protocol if row.variant == variant and row.agent == phase]
            if records:
                rows.append({'variant': variant, 'phase': phase, 'games': len(records),
                             'completed': sum(r.completed for r in records), 'falls': sum(r.falls for r in records),
                             'stuck': sum(r.stuck for r in records),
                             'mean_time_s': round(float(np.mean([r.time_s for r in records])), 2),
                             'mean_cost_s': round(float(np.mean([r.cost_s for r in records])), 2),
                             'longest_without_fall': _longest_without_fall(records)})
    return rows


def _interval_text(t: Interval) -> str:
    return f'{t.mean:+.2f} [{t.low:+.2f}, {t.high:+.2f}]' if t.n > 1 else f'{t.mean:+.2f}'


def _summary(demos: Sequence[GameRecord], curves: Sequence[Curve], fig6: Sequence[GameRow], board: str,
             protocol: Sequence[dict[str, object]]) -> str:
    average = float(np.mean([d.cost_s for d in demos]))
    w = curves[0].window
    n = curves[0].trials
    lines = [f'demonstrations: {", ".join(f"{d.cost_s:.2f}" for d in demos)} s; average {average:.2f} s, '
             f'fastest {min(d.cost_s for d in demos):.2f} s',
             '',
             f"Fig. 6 on board '{board}', {len(curves[0].runs)} runs (3-game mean cost, s; 95 % interval over the runs)",
             f'{"agent":<12} {"trial 1":>8} {f"trials 1-{w}":>12} {f"trials {n - w + 1}-{n}":>12}'
             f' {"last minus first [95 % interval]":>34} {"game mean":>10} {"falls":>6} {"stuck":>6}']
    for curve in curves:
        records = [row.record for row in fig6 if row.agent == curve.agent]
        lines.append(f'{curve.agent:<12} {curve.trial(0).mean:8.2f} {curve.first().mean:12.2f} {curve.last().mean:12.2f}'
                     f' {_interval_text(curve.change()):>34} {np.mean([r.cost_s for r in records]):10.2f}'
                     f' {sum(r.falls for r in records):6d} {sum(r.stuck for r in records):6d}')
    lines += ['', f'{"protocol":<16} {"phase":<12} {"games":>6} {"completed":>10} {"falls":>6} {"stuck":>6}'
              f' {"mean cost (s)":>14} {"longest run without a fall":>27}']
    for row in protocol:
        lines.append(f'{row["variant"]!s:<16} {row["phase"]!s:<12} {row["games"]:6d} {row["completed"]:10d}'
                     f' {row["falls"]:6d} {row["stuck"]:6d} {row["mean_cost_s"]:14.2f} {row["longest_without_fall"]:27d}')
    return '\n'.join(lines)


def _noisy(variant: BoardVariant, dynamics_noise: float) -> CellParams:
    """The variant's cell with the random accelerations every board of the experiment has."""
    return dataclasses.replace(variant.cell, marble=dataclasses.replace(variant.cell.marble,
                                                                       acceleration_noise=dynamics_noise))


def run(*, database: Path, out_dir: Path, layout: Path, agent_file: Path, demos: Sequence[GameRecord], trials: int,
        runs: int, seed: int, board: BoardVariant, variants: Sequence[BoardVariant], dynamics_noise: float,
        protocol_games: tuple[int, int, int], workers: int, out: TextIO, progress: TextIO) -> list[GameRow]:
    """Fig. 6 on ``board`` over ``runs`` independent runs, and the protocol on each of ``variants``; every game's
    row (also written to ``games.csv``; the curves to ``fig6.csv`` and ``fig6.png``, the protocol to ``protocol.csv``)."""
    out_dir.mkdir(parents=True, exist_ok=True)
    with PrimitiveDatabase(database, task='maze') as observed:  # a version 1 file is brought up to date once, here
        observed.snapshot()
    before, practice_n, after = protocol_games
    fig6_games, protocol_seed = trials * GAMES_PER_TRIAL, seed + trials * GAMES_PER_TRIAL

    def job(experiment: str, variant: BoardVariant, learn_into: str | None, *phases: Phase, replicate: int = 0) -> Job:
        return Job(experiment=experiment, phases=phases, database=database,
                   learn_into=out_dir / learn_into if learn_into else None, layout=layout, agent_file=agent_file,
                   cell=_noisy(variant, dynamics_noise), variant=variant.name, replicate=replicate)

    jobs = []
    for r in range(runs):
        first = seed + r * _REPLICATE_SEEDS
        jobs.append(job('fig6', board, f'practice_{r}.db', Phase(agent='practice', games=fig6_games, first_seed=first,
                                                                  trial=0), replicate=r))
        # The observation-only agent learns nothing, so its games are independent: split into parts that
        # keep the workers busy while the practising agents play their long sequences.
        jobs += [job('fig6', board, None, Phase(agent='observation', games=min(_OBSERVATION_PART, fig6_games - start),
                                                first_seed=first + start, trial=0, first_game=start + 1), replicate=r)
                 for start in range(0, fig6_games, _OBSERVATION_PART)]
    for variant in variants:  # every variant meets the same seeds: the boards differ, not the luck
        jobs += [job('protocol', variant, None, Phase(agent='observation', games=before, first_seed=protocol_seed,
                                                       trial=1)),
                 job('protocol', variant, f'protocol_{variant.name}.db',
                     Phase(agent='practice', games=practice_n, first_seed=protocol_seed + before, trial=2),
                     Phase(agent='practised', games=after, first_seed=protocol_seed + before + practice_n, trial=3))]
    played = [row for rows in play_jobs(jobs, workers=workers, progress=Progress(sum(j.games for j in jobs), progress))
              for row in rows]
    order = {agent: i for i, agent in enumerate(('person', 'observation', 'practice', 'practised'))}
    fig6 = sorted((row for row in played if row.experiment == 'fig6'),
                  key=lambda row: (order[row.agent], row.replicate, row.game))
    protocol = sorted((row for row in played if row.experiment == 'protocol'),
                      key=lambda row: ([v.name for v in variants].index(row.variant), order[row.agent], row.game))
    rows = [GameRow(experiment='demonstration', agent='person', trial=0, game=i + 1, seed=-1, record=d, points=0)
            for i, d in enumerate(demos)] + fig6 + protocol

    _write_csv(out_dir / 'games.csv', _FIELDS, [row.csv_row() for row in rows])
    curves = [Curve.of(agent, [row for row in fig6 if row.agent == agent]) for agent in ('observation', 'practice')]
    _write_csv(out_dir / 'fig6.csv', ('agent', 'trial', 'runs', 'mean_cost_s', 'ci95_low_s', 'ci95_high_s'),
               _fig6_rows(curves))
    table = _protocol_rows(protocol, [v.name for v in variants])
    if table:
        _write_csv(out_dir / 'protocol.csv', tuple(table[0]), table)
    _plot(out_dir / 'fig6.png', demos, curves, board.name)
    print(_summary(demos, curves, fig6, board.name, table), file=out)
    print(f'\n{out_dir}: games.csv ({len(rows)} games), fig6.csv, fig6.png, protocol.csv; what was learned: '
          f'practice_<run>.db, protocol_<variant>.db', file=out, flush=True)
    return rows


def _variant(path: Path) -> BoardVariant:
    """A variant file as given, or inside the installed config directory (``maze/variants/...``)."""
    return load_variant(path if path.exists() else resolve_config_path(path))


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog='maze_practice', description=__doc__.split('\n\n')[0])
    parser.add_argument('--database', type=Path, required=True,
                        help='the observed primitive database (only read: the agents learn into copies)')
    parser.add_argument('--out', type=Path, default=Path('results/practice'), help='folder for the CSV, plot and databases')
    parser.add_argument('--bags', type=Path, nargs='+', help='the demonstrations the database was built from '
                        '(for their times); default: the bags the database names')
    parser.add_argument('--trials', type=int, default=30, help=f'Fig. 6 trials of {GAMES_PER_TRIAL} games per agent')
    parser.add_argument('--runs', type=int, default=5,
                        help=f'independent Fig. 6 runs (run r plays from seed + r * {_REPLICATE_SEEDS}), for the intervals')
    parser.add_argument('--protocol', type=int, nargs=3, default=(10, 30, 10), metavar=('BEFORE', 'PRACTICE', 'AFTER'),
                        help='games of the hardware protocol: observation only, practice, then practised')
    parser.add_argument('--seed', type=int, default=0, help='game i of an agent uses seed + i')
    parser.add_argument('--dynamics-noise', type=float, default=1.0,
                        help="standard deviation (m/s^2) of random accelerations of the marble, as maze_sim's dynamics_noise")
    parser.add_argument('--variant', type=Path,
                        help='board variant file (maze_sim parameters, config/maze/variants/) Fig. 6 is played on, and '
                             'the protocol unless --variants; default: the nominal board')
    parser.add_argument('--variants', type=Path, nargs='+',
                        help='board variant files to play the protocol on, each (default: the --variant board)')
    parser.add_argument('--layout', default='maze/layouts/serpentine.yaml',
                        help='layout file; a relative path is looked up in the installed config directory')
    parser.add_argument('--agent', default='maze/agent.yaml', help='the agent parameter file the nodes read')
    parser.add_argument('--workers', type=int, default=os.cpu_count() or 1,
                        help='processes playing the independent sequences of games at once (results do not change)')
    args = parser.parse_args(argv)
    if args.trials < 1 or args.runs < 1 or min(args.protocol) < 0:
        parser.error('--trials and --runs must be at least 1 and --protocol counts non-negative')
    if not 0.0 <= args.dynamics_noise <= 2.0:
        parser.error('--dynamics-noise must be within [0, 2] m/s^2')
    try:
        board = _variant(args.variant) if args.variant else NOMINAL
        variants = [_variant(path) for path in args.variants] if args.variants else [board]
        if len({v.name for v in variants}) < len(variants):
            raise VariantError(f'two variants of one name: {", ".join(v.name for v in variants)}')
        layout = resolve_config_path(args.layout)
        load_layout(layout)  # a bad layout is named here, not in a worker, as is a database built for another
        with PrimitiveDatabase(args.database, task='maze', environment=Environment.of_file(layout)) as database:
            sources = database.sources(origin='observed')
        bags = args.bags or [Path(source) for source in sources]
        demos = demonstration_records(bags)
        run(database=args.database, out_dir=args.out, layout=layout, agent_file=resolve_config_path(args.agent),
            demos=demos, trials=args.trials, runs=args.runs, seed=args.seed, board=board, variants=variants,
            dynamics_noise=args.dynamics_noise, protocol_games=tuple(args.protocol), workers=args.workers,
            out=sys.stdout, progress=sys.stderr)
    except (LayoutError, DatabaseError, SelectionError, BagError, envelope.EncodingError, OSError, ValueError) as error:
        print(f'maze_practice: {error}', file=sys.stderr)
        return 2
    return 0


if __name__ == '__main__':
    sys.exit(main())
