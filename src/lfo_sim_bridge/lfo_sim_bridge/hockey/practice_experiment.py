"""``hockey_practice``: the paper's Fig. 5, the robot's shots before, during and after it learns from its own, in one process.

    ros2-run lfo_sim_bridge hockey_practice --database var/hockey/observed.db --out results/hockey_practice

For each shot kind (``--kinds``, straight and bank shots; the paper shows straight ones), ``--shots``
seeded shots at pucks at rest in the robot's reach, at targets across the person's goal mouth
(:func:`~lfo_sim_bridge.hockey.drills.drills`), taken by the agent's own controller for the kind:

- shots 1 to ``--observed`` (200) with the environment models learned from the person's play (the
  observed database's samples);
- the next ``--practice`` (100) while it practises: every shot is watched as the person's play was,
  by the same recogniser (:class:`~lfo_primitives_ros.hockey.practice.ShotLearning`) from what the
  cell shows (the puck and the robot's paddle at the camera's 60 Hz, with the tracker's noise), and
  its samples are stored, marked practice, in one transaction into a copy of the database; the
  models are learned again from it before the next shot, as the paper's agent "immediately" gives
  them to its models;
- the rest (200) with the models after practice;
- and all of them again, the same targets and seeds, by the agent that plans with the simulator's
  exact dynamics (:class:`~lfo_primitives_ros.hockey.models.ExactModels`): the noise floor.

The shots are taken with the same core objects the graph runs (the driver's command handling and
shaping, the controllers from ``config/hockey/agent.yaml``, the recogniser, the database, the
models), no ROS. Then the agent before and after practice plays ``--games`` seeded games against the
person (both kinds' practice in its database), on the same seeds.

Writes into ``--out``: ``shots.csv`` (every shot), ``fig5.png`` (per kind, the running average of
five shots' absolute error, both lines), ``practice-<kind>.db`` (what each kind's practice learned)
and ``practised.db`` (both), and prints a summary table. Exit code 2 naming the file when an input
cannot be used.
"""

from __future__ import annotations

import argparse
import csv
import dataclasses
import math
import multiprocessing
import statistics
import sys
import time
from collections.abc import Callable, Sequence
from concurrent.futures import Future, ProcessPoolExecutor
from dataclasses import asdict, dataclass, field
from pathlib import Path
from queue import Empty, Queue
from typing import TextIO

import numpy as np

from lfo_msgs_py.config import resolve_config_path
from lfo_msgs_py.values import ObjectState
from lfo_primitives_ros.framework.database import DatabaseError, Environment, ModelSample, PrimitiveDatabase
from lfo_primitives_ros.framework.selection import SelectionError
from lfo_primitives_ros.framework.stepping import Controller
from lfo_primitives_ros.hockey import task
from lfo_primitives_ros.hockey.models import EnvironmentModels, ExactModels, LearnedModels
from lfo_primitives_ros.hockey.practice import FollowedModels, ShotLearning
from lfo_primitives_ros.hockey.table import Table, TableError, load_table
from lfo_sim_bridge.harness import Progress, fresh_copy
from lfo_sim_bridge.hockey.cell import Snapshot
from lfo_sim_bridge.hockey.drills import Drill, drills, shot_drill
from lfo_sim_bridge.hockey.experiment import Setup, driver_reach, hockey_agent, play_games
from lfo_sim_bridge.hockey.in_process import PLANTS
from lfo_sim_bridge.hockey.play import GameResult, PlayParams

__all__ = ['Line', 'ShotRow', 'main', 'paired_difference', 'run', 'running_average', 'summary']

_TASK = 'hockey'
_CHUNK = 25
"""Shots per job where the models do not change: enough to pay for a worker's set-up, few enough to share out."""
VISION_NOISE_M = 0.0005
"""The sd (m) of the noise put on the positions the recogniser watches: about the tracker's on the table."""


@dataclass(frozen=True, kw_only=True)
class Line:
    """One line of Fig. 5: which models plan the shots and, for the practising agent, which phase of it."""

    kind: str
    models: str
    """``learned`` (from a database's samples) or ``exact``."""
    phase: str
    """``observed``, ``practice``, ``practised`` (the learned line's three parts) or ``exact``."""


@dataclass(frozen=True, kw_only=True)
class ShotRow:
    """One shot as ``shots.csv`` has it."""

    kind: str
    shot: int
    """1-based, in the order the drills were drawn: the same number is the same target and seed in both lines."""
    line: str
    """``learned`` or ``exact``."""
    phase: str
    seed: int
    puck_x: float
    puck_y: float
    target_y: float
    crossed_y: float | None
    error_m: float | None
    outcome: str
    speed: float
    simulated_s: float
    samples: int
    """Practice samples this shot added to the models (its own, recognised as the person's were)."""


@dataclass(frozen=True, kw_only=True)
class _Job:
    """Shots ``first`` to ``last`` (0-based, inclusive) of one line: with fixed models, or learning into ``learn_into``."""

    line: Line
    first: int
    last: int
    shots: int
    seed: int
    database: Path
    """The database the learned models are read from (unused for the exact line)."""
    learn_into: Path | None = None
    table: Table = field(repr=False)
    urdf: Path
    agent_file: Path
    plant: str
    vision_noise_m: float


_DRILLS: dict[tuple[str, int, int], list[Drill]] = {}


def _drills(kind: str, shots: int, seed: int) -> list[Drill]:
    if (kind, shots, seed) not in _DRILLS:
        _DRILLS[kind, shots, seed] = drills(shots, seed=seed, kinds=(kind,))
    return _DRILLS[kind, shots, seed]


def _controller(job: _Job, models: EnvironmentModels, *, follow: Callable[[], EnvironmentModels] | None = None) -> Controller:
    """The agent's controller for the job's kind, as ``config/hockey/agent.yaml`` makes it, planning with ``models``
    (with ``follow``, with the newest models it gives as each shot begins)."""
    with PrimitiveDatabase(job.database, task=_TASK) as database:
        points = database.snapshot()
    agent = hockey_agent(points, job.table, job.agent_file, models, job.urdf, follow=follow)
    return agent.loop.controllers[job.line.kind]


def _models(job: _Job, database: Path) -> EnvironmentModels:
    if job.line.models == 'exact':
        return ExactModels(job.table)
    with PrimitiveDatabase(database, task=_TASK) as opened:
        return LearnedModels.from_database(opened)


class _Watcher:
    """What the cell's camera shows of a drill, fed to the recogniser as vision would: the puck and both paddles
    at every frame, positions with the tracker's noise (the robot's paddle comes from its own kinematics)."""

    def __init__(self, learning: ShotLearning | None, *, noise_m: float, seed: int) -> None:
        self.learning = learning
        self._noise_m = noise_m
        self._rng = np.random.default_rng(seed)
        self.last_s = 0.0

    def __call__(self, scene: Snapshot) -> None:
        self.last_s = scene.time_s
        if self.learning is None:
            return  # a shot nothing learns from: only how long it took
        stamp_ns = round(scene.time_s * 1e9)
        noise = self._rng.normal(0.0, self._noise_m, 4) if self._noise_m > 0 else np.zeros(4)
        robot, person = scene.robot_paddle, scene.person_paddle
        self.learning.on_robot_paddle(stamp_ns, robot.x, robot.y, robot.vx, robot.vy)
        self.learning.on_person_paddle(ObjectState(stamp_ns=stamp_ns, frame_id='table', object_name='person_paddle',
                                                   x=person.x + noise[2], y=person.y + noise[3], vx=math.nan, vy=math.nan))
        if scene.puck is not None:
            self.learning.on_puck(ObjectState(stamp_ns=stamp_ns, frame_id='table', object_name='puck',
                                              x=scene.puck.x + noise[0], y=scene.puck.y + noise[1], vx=math.nan,
                                              vy=math.nan))


def _shoot(job: _Job, drill: Drill, controller: Controller, number: int, *, watch: ShotLearning | None) -> tuple[
        ShotRow, list[ModelSample]]:
    """One drill; its row and, when ``watch`` learns from it, the practice samples it gave."""
    watcher = _Watcher(watch, noise_m=job.vision_noise_m, seed=drill.seed)
    shot = shot_drill(drill, controller, table=job.table, urdf=job.urdf, plant=job.plant, observer=watcher)
    samples = [s for batch in watch.finish() for s in batch.samples] if watch is not None else []
    target = drill.sub_goal['target_y']
    row = ShotRow(kind=drill.kind, shot=number + 1, line=job.line.models, phase=job.line.phase, seed=drill.seed,
                  puck_x=drill.puck[0], puck_y=drill.puck[1], target_y=target,
                  crossed_y=None if shot is None else shot.crossed_y, error_m=None if shot is None else shot.error_m,
                  outcome='not struck' if shot is None else shot.outcome, speed=0.0 if shot is None else shot.speed,
                  simulated_s=watcher.last_s, samples=len(samples))
    return row, samples


def run_job(job: _Job, report: Callable[[str, float], None]) -> tuple[list[ShotRow], list[ModelSample]]:
    """The job's shots in order; and the practice samples it stored (learning jobs only)."""
    targets = _drills(job.line.kind, job.shots, job.seed)
    label = f'{job.line.kind} {job.line.phase}'
    rows: list[ShotRow] = []
    learned: list[ModelSample] = []
    if job.learn_into is None:
        controller = _controller(job, _models(job, job.database))
        for number in range(job.first, job.last + 1):
            row, _ = _shoot(job, targets[number], controller, number, watch=None)
            rows.append(row)
            report(label, row.simulated_s)
        return rows, learned
    with fresh_copy(job.database, job.learn_into, task=_TASK) as database:
        models = FollowedModels(database.path, period_s=None)  # as the graph's controllers follow the learner's file
        controller = _controller(job, models.current, follow=lambda: models.current)
        for number in range(job.first, job.last + 1):
            models.refresh(database)  # the shot begins with every shot learned so far
            row, samples = _shoot(job, targets[number], controller, number,
                                  watch=ShotLearning(job.table, source=f'practice:{job.line.kind}', follow_games=False))
            if samples:
                database.add_samples(samples)  # the shot's samples in one transaction: the next shot plans with them
            learned += samples
            rows.append(row)
            report(label, row.simulated_s)
    return rows, learned


def _run_reporting(job: _Job, queue: Queue) -> tuple[list[ShotRow], list[ModelSample]]:
    return run_job(job, lambda label, simulated_s: queue.put((label, simulated_s)))


def _chunks(template: _Job, line: Line, first: int, last: int) -> list[_Job]:
    return [dataclasses.replace(template, line=line, first=start, last=min(start + _CHUNK - 1, last))
            for start in range(first, last + 1, _CHUNK)]


def run_shots(template: _Job, *, out_dir: Path, kinds: Sequence[str], observed: int, practice: int, jobs: int,
              progress: Progress) -> tuple[list[ShotRow], list[ModelSample]]:
    """Every shot of both lines of every kind, over ``jobs`` processes.

    Each kind's practice is one sequential job (every shot learns from the ones before); it starts first, the
    fixed-model chunks fill the other workers meanwhile, and its practised shots follow once it is done."""
    shots = template.shots
    rows: list[ShotRow] = []
    samples: list[ModelSample] = []
    learning = {kind: dataclasses.replace(template, line=Line(kind=kind, models='learned', phase='practice'), first=observed,
                                          last=observed + practice - 1, learn_into=out_dir / f'practice-{kind}.db')
                for kind in kinds if practice > 0}
    fixed = [job for kind in kinds for job in
             _chunks(template, Line(kind=kind, models='learned', phase='observed'), 0, observed - 1)
             + _chunks(template, Line(kind=kind, models='exact', phase='exact'), 0, shots - 1)]

    def practised(kind: str) -> list[_Job]:
        after = dataclasses.replace(template, database=learning[kind].learn_into) if kind in learning else template
        return _chunks(after, Line(kind=kind, models='learned', phase='practised'), observed + practice, shots - 1)

    fixed += [job for kind in kinds if kind not in learning for job in practised(kind)]  # no practice: nothing to wait for
    if jobs <= 1:
        for job in [*learning.values(), *fixed, *(j for kind in learning for j in practised(kind))]:
            done, learned = run_job(job, progress.advance)
            rows += done
            samples += learned
        return rows, samples
    context = multiprocessing.get_context('fork')
    with context.Manager() as manager, ProcessPoolExecutor(max_workers=jobs, mp_context=context) as pool:
        queue = manager.Queue()
        pending: dict[Future, str | None] = {pool.submit(_run_reporting, job, queue): kind for kind, job in learning.items()}
        pending |= {pool.submit(_run_reporting, job, queue): None for job in fixed}
        while pending:
            try:
                progress.advance(*queue.get(timeout=0.2))
            except Empty:
                pass
            for future in [f for f in pending if f.done()]:
                kind = pending.pop(future)
                done, learned = future.result()
                rows += done
                samples += learned
                if kind is not None:
                    pending |= {pool.submit(_run_reporting, job, queue): None for job in practised(kind)}
        while not queue.empty():
            progress.advance(*queue.get())
    return rows, samples


def _mean_abs(rows: Sequence[ShotRow]) -> float:
    errors = [abs(r.error_m) for r in rows if r.error_m is not None]
    return statistics.fmean(errors) if errors else math.nan


def running_average(rows: Sequence[ShotRow], window: int = 5) -> list[float]:
    """Per shot, the mean absolute error of the last ``window`` shots that crossed (the paper's Fig. 5 line)."""
    errors = [abs(r.error_m) if r.error_m is not None else math.nan for r in sorted(rows, key=lambda r: r.shot)]
    out = []
    for i in range(len(errors)):
        part = [e for e in errors[max(0, i - window + 1):i + 1] if not math.isnan(e)]
        out.append(statistics.fmean(part) if part else math.nan)
    return out


def _plot(path: Path, rows: Sequence[ShotRow], kinds: Sequence[str], observed: int, practice: int,
          goal_half_m: float) -> None:
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    figure, axes = plt.subplots(len(kinds), 1, figsize=(9, 4.4 * len(kinds)), dpi=120, squeeze=False)
    for ax, kind in zip(axes[:, 0], kinds, strict=True):
        for line, style, label in (('learned', '-', 'agent: observed models, then practising, then practised'),
                                   ('exact', ':', "agent with the simulator's exact models (noise floor)")):
            of_line = sorted((r for r in rows if r.kind == kind and r.line == line), key=lambda r: r.shot)
            ax.plot([r.shot for r in of_line], [100 * e for e in running_average(of_line)], style,
                    color='tab:blue' if line == 'learned' else 'k', linewidth=1.2, label=label)
        ax.axvspan(observed + 0.5, observed + practice + 0.5, color='tab:orange', alpha=0.12,
                   label='practice: its own shots added to the models')
        ax.axhline(100 * goal_half_m, color='tab:red', linestyle='--', linewidth=0.8,
                   label='half the goal mouth (a shot at its centre still scores)')
        ax.set_title(f'{kind.replace("_", " ")}s (cf. the paper, Fig. 5)')
        ax.set_xlabel('shot')
        ax.set_ylabel('|error| at the goal line (cm),\nrunning average of 5')
        ax.set_ylim(bottom=0)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, loc='upper center', bbox_to_anchor=(0.5, -0.22), ncols=2, frameon=False)
    figure.tight_layout()
    figure.savefig(path)
    plt.close(figure)


def _phase_rows(rows: Sequence[ShotRow], kind: str, line: str, first: int, last: int) -> list[ShotRow]:
    return [r for r in rows if r.kind == kind and r.line == line and first <= r.shot <= last]


def paired_difference(learned: Sequence[ShotRow], exact: Sequence[ShotRow]) -> tuple[float, float]:
    """The 95 % interval of the mean of |error| learned minus |error| exact, shot by shot over the shots both lines
    measured (the same target and seed: the shot's own difficulty cancels). An interval above zero is a line
    measurably worse than the floor; NaN with fewer than two pairs."""
    floor = {r.shot: abs(r.error_m) for r in exact if r.error_m is not None}
    pairs = [abs(r.error_m) - floor[r.shot] for r in learned if r.error_m is not None and r.shot in floor]
    if len(pairs) < 2:
        return math.nan, math.nan
    half = 1.96 * statistics.stdev(pairs) / math.sqrt(len(pairs))
    mean = statistics.fmean(pairs)
    return mean - half, mean + half


def summary(rows: Sequence[ShotRow], kinds: Sequence[str], *, observed: int, practice: int, shots: int,
            counts: dict[str, dict[str, int]]) -> str:
    """Mean absolute error per phase beside the exact models' over the same shots, and the goals."""
    lines = [f"{'kind':<14} {'shots':>9} {'phase':>10} {'crossed':>8} {'mean |error|':>13} {'exact, same shots':>18} "
             f"{'ratio':>6} {'difference, 95 % interval':>26} {'into goal':>10} {'exact':>6}"]
    phases = [('observed', 1, observed), ('practice', observed + 1, observed + practice),
              ('practised', observed + practice + 1, shots)]
    for kind in kinds:
        for phase, first, last in phases:
            if first > last:
                continue
            learned = _phase_rows(rows, kind, 'learned', first, last)
            exact = _phase_rows(rows, kind, 'exact', first, last)
            mean, floor = _mean_abs(learned), _mean_abs(exact)
            low, high = paired_difference(learned, exact)
            lines.append(f'{kind:<14} {f"{first}-{last}":>9} {phase:>10} '
                         f'{sum(r.error_m is not None for r in learned):>4}/{len(learned):<3} {100 * mean:>10.2f} cm '
                         f'{100 * floor:>15.2f} cm {mean / floor:>6.2f} {f"{100 * low:+.2f} to {100 * high:+.2f} cm":>26} '
                         f'{sum(r.outcome == "goal" for r in learned):>10} {sum(r.outcome == "goal" for r in exact):>6}')
    lines += ['', 'what the practised models know, samples per model: ' + '; '.join(
        f'{origin} ' + ', '.join(f'{model} {n}' for model, n in sorted(by.items())) for origin, by in counts.items())]
    return '\n'.join(lines)


def _write_csv(path: Path, rows: Sequence[ShotRow]) -> None:
    with path.open('w', newline='') as file:
        writer = csv.DictWriter(file, fieldnames=list(ShotRow.__dataclass_fields__))
        writer.writeheader()
        for row in sorted(rows, key=lambda r: (r.kind, r.line, r.shot)):
            writer.writerow(asdict(row))


def _games(setups: dict[str, Setup], *, games: int, seed: int, jobs: int, out: TextIO) -> dict[str, list[GameResult]]:
    results = {}
    for name, setup in setups.items():
        print(f'== the agent {name}', file=out)
        results[name] = play_games(setup, ['learned'], games=games, seed=seed, jobs=jobs, out=out)['learned']
    return results


def run(*, database: Path, out_dir: Path, table: Table, urdf: Path, agent_file: Path, kinds: Sequence[str], shots: int,
        observed: int, practice: int, games: int, game_s: float, seed: int, jobs: int, plant: str, vision_noise_m: float,
        out: TextIO, progress: TextIO) -> list[ShotRow]:
    """The shots of every kind (``shots.csv``, ``fig5.png``), the summary, then the games before and after practice."""
    out_dir.mkdir(parents=True, exist_ok=True)
    driver_reach(urdf)  # the arm's workspace map (seconds), made once here and inherited by every worker
    template = _Job(line=Line(kind=kinds[0], models='learned', phase='observed'), first=0, last=-1, shots=shots,
                    seed=seed, database=database, table=table, urdf=urdf,
                    agent_file=agent_file, plant=plant, vision_noise_m=vision_noise_m)
    bar = Progress(len(kinds) * 2 * shots, progress, unit='shots', every=50)
    rows, samples = run_shots(template, out_dir=out_dir, kinds=kinds, observed=observed, practice=practice, jobs=jobs,
                              progress=bar)
    with fresh_copy(database, out_dir / 'practised.db', task=_TASK) as practised:
        practised.add_samples(samples)  # both kinds' practice: the agent the games play after it
        counts = {origin: practised.sample_counts(origin=origin) for origin in ('observed', 'practice')}
    _write_csv(out_dir / 'shots.csv', rows)
    _plot(out_dir / 'fig5.png', rows, kinds, observed, practice, (table.goal_width / 2 - table.puck_radius))
    print(f'Fig. 5: {shots} shots of each kind at targets on the goal line, mean |crossing - target| per phase, beside '
          f'the exact models over the same targets and seeds', file=out)
    print(summary(rows, kinds, observed=observed, practice=practice, shots=shots, counts=counts), file=out)
    print(f'\n{out_dir / "shots.csv"}: {len(rows)} shots; {out_dir / "fig5.png"}; what practice learned: '
          f'{out_dir / "practised.db"}', file=out, flush=True)
    if games > 0:
        params = PlayParams(duration_s=game_s, tally=True, plant=plant)
        setups = {'before practice': Setup(database=database, agent_file=agent_file, table=table, urdf=urdf, params=params),
                  'after practice': Setup(database=out_dir / 'practised.db', agent_file=agent_file, table=table, urdf=urdf,
                                          params=params)}
        results = _games(setups, games=games, seed=seed, jobs=jobs, out=out)
        for name, played in results.items():
            goals_for = sum(r.score['robot'] for r in played)
            against = sum(r.score['person'] for r in played)
            print(f'the agent {name}: {goals_for} goals for, {against} against over the same {games} games '
                  f'(goal difference {goals_for - against:+d})', file=out)
    return rows


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog='hockey_practice', description=__doc__.split('\n\n')[0])
    parser.add_argument('--database', type=Path, required=True, help='the observed primitive database (never written)')
    parser.add_argument('--out', type=Path, default=Path('results/hockey_practice'))
    parser.add_argument('--kinds', nargs='+', choices=task.SHOT_KINDS, default=list(task.SHOT_KINDS))
    parser.add_argument('--shots', type=int, default=500, help='shots of each kind, each line')
    parser.add_argument('--observed', type=int, default=200, help='shots with the models from observation')
    parser.add_argument('--practice', type=int, default=100, help='shots learned from as they are made')
    parser.add_argument('--games', type=int, default=10, help='games against the person before and after practice (0: none)')
    parser.add_argument('--game-s', type=float, default=60.0)
    parser.add_argument('--seed', type=int, default=0)
    parser.add_argument('--jobs', type=int, default=2, help='processes')
    parser.add_argument('--plant', choices=tuple(PLANTS), default='kinematic',
                        help="the robot's paddle: the driver's reference on a mallet (kinematic) or the humanoid's arm")
    parser.add_argument('--vision-noise-m', type=float, default=VISION_NOISE_M,
                        help='sd of the noise on the positions the recogniser watches (m)')
    parser.add_argument('--table', default='hockey/table.yaml')
    parser.add_argument('--urdf', default='hockey/humanoid.urdf')
    parser.add_argument('--agent', default='hockey/agent.yaml')
    args = parser.parse_args(argv)
    if not 0 < args.observed <= args.shots or args.practice < 0 or args.observed + args.practice > args.shots:
        parser.error('need 0 < --observed, 0 <= --practice and --observed + --practice <= --shots')
    if args.jobs < 1 or args.game_s <= 0 or args.games < 0 or not 0 <= args.vision_noise_m < 0.01:
        parser.error('--jobs must be at least 1, --game-s positive, --games not negative, --vision-noise-m in [0, 0.01)')
    started = time.perf_counter()
    try:
        table_path = resolve_config_path(args.table)
        table = load_table(table_path)
        urdf, agent_file = resolve_config_path(args.urdf), resolve_config_path(args.agent)
        # A bad file, or one built for another table, is named here, before any shot.
        with PrimitiveDatabase(args.database, task=_TASK, environment=Environment.of_file(table_path)) as database:
            LearnedModels.from_database(database)
            database.snapshot()
    except (TableError, DatabaseError, SelectionError, OSError, ValueError) as error:
        print(f'hockey_practice: {error}', file=sys.stderr)
        return 2
    run(database=args.database, out_dir=args.out, table=table, urdf=urdf, agent_file=agent_file, kinds=args.kinds,
        shots=args.shots, observed=args.observed, practice=args.practice, games=args.games, game_s=args.game_s,
        seed=args.seed, jobs=args.jobs, plant=args.plant, vision_noise_m=args.vision_noise_m, out=sys.stdout,
        progress=sys.stderr)
    print(f'{time.perf_counter() - started:.0f} s wall in all', file=sys.stdout)
    return 0


if __name__ == '__main__':
    sys.exit(main())
