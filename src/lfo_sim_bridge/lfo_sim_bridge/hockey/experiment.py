"""``hockey_experiment``: the hockey agent against the scripted person in one process, and the baseline on the same games.

    ros2-run lfo_sim_bridge hockey_experiment --database var/hockey/observed.db --games 10 --game-s 60

The same core objects the graph runs (the simulated cell, the real arm driver over the joint
controller's bytes, the selector, the executive and the five controllers, configured from
``config/hockey/agent.yaml``) play seeded games of ``--game-s`` seconds from the true puck (no camera
or vision in the loop); game ``i`` of a run with ``--seed s`` is simulated with seed ``s + i``. Each
game's row is printed as it ends (goals for and against, the robot's shots by kind, on target, its
saves), then the totals; then the hand-written baseline plays the same seeds, so the two goal
differences compare over the same games. The shot accuracy table gives, for the agent's straight
and bank shots, how far from its target each crossed the person's goal line (mean and median
absolute error), with the environment models learned from the database's samples and with the
simulator's exact ones (``--models both``: the exact agent plays the same seeds too; the table's
noise is the same for both).

Exit code 2 with the file named when the database or the parameter file cannot be used, or the database was
built for another table than ``--table`` (or records none).
"""

from __future__ import annotations

import argparse
import bisect
import math
import multiprocessing
import statistics
import sys
import time
from collections import Counter
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
from pathlib import Path
from typing import TextIO

from lfo_msgs_py.config import resolve_config_path
from lfo_msgs_py.values import PaddlePoint, PaddleTrajectory
from lfo_primitives_ros.framework.agent import Agent, agent_from_parameters
from lfo_primitives_ros.framework.database import DatabaseError, Environment, PointSet, PrimitiveDatabase
from lfo_primitives_ros.framework.selection import SelectionError
from lfo_primitives_ros.framework.stepping import AgentLoop
from lfo_primitives_ros.hockey.arm_driver import ArmDriverParams, Workspace
from lfo_primitives_ros.hockey.controllers import controller_maker
from lfo_primitives_ros.hockey.models import EnvironmentModels, ExactModels, LearnedModels
from lfo_primitives_ros.hockey.puck_model import PuckBelief
from lfo_primitives_ros.hockey.table import Table, TableError, load_table
from lfo_primitives_ros.hockey.task import KINDS, SHOT_KINDS, Observation
from lfo_sim_bridge.hockey.drills import Drill, drill_shots, drills, shot_drill
from lfo_sim_bridge.hockey.in_process import PLANTS, arm_model
from lfo_sim_bridge.hockey.play import GameResult, PlayParams, RobotPlayer, play_game
from lfo_sim_bridge.hockey.tally import RobotShot

__all__ = ['Accuracy', 'AgentRobot', 'Drill', 'Setup', 'drill_shots', 'drills', 'hockey_agent', 'main', 'play_games',
           'shot_accuracy', 'shot_drill']

class AgentRobot:
    """The agent's loop (selector, executive, controllers) as a robot player: one observation per sighting.

    A sighting is the robot's :class:`~lfo_primitives_ros.hockey.task.Observation` (the puck, its own
    paddle from the driver's kinematics; the robot plays from -x, so no turn is needed). While the
    puck is out of play the loop stops (nothing runs, nothing is commanded: the driver holds the paddle).
    """

    def __init__(self, loop: AgentLoop) -> None:
        self.loop = loop
        self.mode = 'none'
        self._last: PuckBelief | None = None
        self._stopped = True
        self._times: list[float] = []
        self._doing: list[tuple[str, float | None]] = []

    def plan(self, now_s: float, puck: PuckBelief | None, paddle: tuple[float, float]) -> Sequence[PaddlePoint] | None:
        stamp_ns = round(now_s * 1e9)
        if puck is None:
            if not self._stopped:
                self.loop.stop(stamp_ns)
                self._stopped = True
            self.mode = 'none'
            return None
        if puck is self._last:
            return None  # a resend of the same sighting: the command on its way stands
        self._last, self._stopped = puck, False
        step = self.loop.step(Observation(stamp_ns=stamp_ns, puck_x=puck.x, puck_y=puck.y, puck_vx=puck.vx,
                                          puck_vy=puck.vy, paddle_x=paddle[0], paddle_y=paddle[1]))
        if step.decision is not None:
            goal = step.decision.sub_goal
            self._times.append(now_s)
            self._doing.append((step.decision.kind, goal.get('target_y') if step.decision.kind in SHOT_KINDS else None))
        active = self.loop.executive.active
        self.mode = active.kind if active is not None else 'none'
        command = step.command
        return command.points if isinstance(command, PaddleTrajectory) else None

    def doing(self, time_s: float) -> tuple[str, float | None]:
        i = bisect.bisect_right(self._times, time_s) - 1
        return self._doing[i] if i >= 0 else ('none', None)


def driver_reach(urdf: str | Path, driver: ArmDriverParams | None = None) -> Workspace:
    """The arm driver's workspace (computed once per process), which the controllers plan in."""
    driver = driver or ArmDriverParams()
    _, kinematics, reachability = arm_model(str(urdf), driver)
    return Workspace(driver, kinematics, reachability)


def hockey_agent(points: PointSet, table: Table, path: Path, models: EnvironmentModels, urdf: str | Path, *,
                 follow: Callable[[], EnvironmentModels] | None = None) -> Agent:
    """The hockey agent its parameter file describes, planning with ``models`` inside the driver's reach (with
    ``follow``, each primitive with the newest models it gives, as the graph's controllers follow practice)."""
    maker = controller_maker(table, models, driver_reach(urdf), follow=follow)
    return agent_from_parameters(points, path, kinds=KINDS, make_controller=maker)


@dataclass(frozen=True, kw_only=True)
class Accuracy:
    """How near their targets shots of one kind crossed the person's goal line."""

    kind: str
    errors_m: tuple[float, ...]
    shots: int
    """Shots of the kind, measured or not (one that stopped short or came back has no crossing)."""

    @property
    def mean_abs_m(self) -> float:
        return statistics.fmean(abs(e) for e in self.errors_m) if self.errors_m else math.nan

    @property
    def median_abs_m(self) -> float:
        return statistics.median(abs(e) for e in self.errors_m) if self.errors_m else math.nan


def shot_accuracy(shots: Sequence[RobotShot]) -> dict[str, Accuracy]:
    out = {}
    for kind in SHOT_KINDS:
        of_kind = [s for s in shots if s.kind == kind]
        errors = tuple(e for e in (s.error_m for s in of_kind) if e is not None)
        out[kind] = Accuracy(kind=kind, errors_m=errors, shots=len(of_kind))
    return out


_HEADER = f"{'game':>5} {'seed':>5} {'for':>4} {'against':>8} {'straight':>9} {'bank':>5} {'defend':>7} {'slow':>5} " \
          f"{'other':>6} {'on target':>10} {'saves':>6}"


def _row(label: str, seed: str, results: Sequence[GameResult]) -> str:
    goals_for = sum(r.score['robot'] for r in results)
    against = sum(r.score['person'] for r in results)
    kinds: Counter[str] = Counter()
    for r in results:
        assert r.robot is not None
        kinds.update(r.robot.kinds)
    other = sum(n for k, n in kinds.items() if k not in ('straight_shot', 'bank_shot', 'defend_goal', 'slow_puck'))
    on_target = sum(r.robot.on_target for r in results if r.robot is not None)
    saves = sum(r.robot.saves for r in results if r.robot is not None)
    return (f'{label:>5} {seed:>5} {goals_for:>4} {against:>8} {kinds["straight_shot"]:>9} {kinds["bank_shot"]:>5} '
            f'{kinds["defend_goal"]:>7} {kinds["slow_puck"]:>5} {other:>6} {on_target:>10} {saves:>6}')


@dataclass(frozen=True, kw_only=True)
class Setup:
    """What a worker process needs to build the players and play a game (the agent itself does not pickle)."""

    database: Path
    agent_file: Path
    table: Table
    urdf: Path
    params: PlayParams


_AGENTS: dict[tuple[Path, str], Agent] = {}
"""The agents of this process, by database and models: built once per worker."""


def _agent(setup: Setup, models: str) -> Agent:
    key = (setup.database, models)
    if key not in _AGENTS:
        with PrimitiveDatabase(setup.database, task='hockey') as database:
            points = database.snapshot()
            made = LearnedModels.from_database(database) if models == 'learned' else ExactModels(setup.table)
        _AGENTS[key] = hockey_agent(points, setup.table, setup.agent_file, made, setup.urdf)
    return _AGENTS[key]


def _play(setup: Setup, player: str, seed: int) -> GameResult:
    """One game: ``player`` is ``baseline`` or the agent's models (``learned``, ``exact``)."""
    robot: RobotPlayer | None = None
    if player != 'baseline':
        agent = _agent(setup, player)
        agent.loop.reset(0)
        robot = AgentRobot(agent.loop)
    return play_game(seed, setup.params, table=setup.table, urdf=setup.urdf, robot=robot)


def play_games(setup: Setup, players: Sequence[str], *, games: int, seed: int, jobs: int,
               out: TextIO) -> dict[str, list[GameResult]]:
    """``games`` seeded games of each player, over ``jobs`` processes; a table per player, a row per game."""
    work = [(player, seed + i) for player in players for i in range(games)]
    if jobs > 1:
        with ProcessPoolExecutor(max_workers=jobs, mp_context=multiprocessing.get_context('fork')) as pool:
            results = list(pool.map(_play, [setup] * len(work), *zip(*work, strict=True)))
    else:
        results = [_play(setup, player, s) for player, s in work]
    runs: dict[str, list[GameResult]] = {player: [] for player in players}
    for (player, _), result in zip(work, results, strict=True):
        runs[player].append(result)
    for player, played in runs.items():
        name = player if player == 'baseline' else f'agent ({player} models)'
        print(f"{name} against the person ({setup.params.duration_s:g} s games); the robot's shots by what it was doing",
              file=out)
        print(_HEADER, file=out)
        for i, result in enumerate(played):
            print(_row(str(i + 1), str(result.seed), [result]) + f'   ({result.wall_s:.1f} s wall)', file=out)
        print(_row('total', '', played) + f'   goal difference {_difference(played):+d}', file=out)
        print(file=out, flush=True)
    return runs


def _difference(results: Sequence[GameResult]) -> int:
    return sum(r.score['robot'] - r.score['person'] for r in results)


def _print_accuracy(title: str, runs: dict[str, list[RobotShot]], out: TextIO) -> None:
    print(f"shot accuracy, {title}: |crossing - target| on the person's goal line (m)", file=out)
    print(f"{'models':>8} {'kind':>14} {'shots':>6} {'crossed':>8} {'mean':>7} {'median':>7} {'on target':>10}", file=out)
    for name, shots in runs.items():
        for kind, accuracy in shot_accuracy(shots).items():
            on_target = sum(s.on_target for s in shots if s.kind == kind)
            print(f'{name:>8} {kind:>14} {accuracy.shots:>6} {len(accuracy.errors_m):>8} {accuracy.mean_abs_m:>7.3f} '
                  f'{accuracy.median_abs_m:>7.3f} {on_target:>10}', file=out)
    print(file=out, flush=True)


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog='hockey_experiment', description=__doc__.split('\n\n')[0])
    parser.add_argument('--database', type=Path, required=True, help='the primitive database the agent selects from')
    parser.add_argument('--games', type=int, default=10)
    parser.add_argument('--game-s', type=float, default=60.0, help='simulated seconds of play per game')
    parser.add_argument('--seed', type=int, default=0)
    parser.add_argument('--models', choices=('learned', 'exact', 'both'), default='both',
                        help="the agent's environment models: learned from the database's samples, the simulator's, or both")
    parser.add_argument('--no-baseline', action='store_true', help='do not play the baseline on the same seeds')
    parser.add_argument('--plant', choices=tuple(PLANTS), default='kinematic',
                        help="the robot's paddle: the humanoid's arm through the real driver (about 1x real time), or "
                             "the driver's reference on a mallet (kinematic, several times faster)")
    parser.add_argument('--jobs', type=int, default=2, help='processes the games are played in')
    parser.add_argument('--drills', type=int, default=10,
                        help='straight and bank shots at pucks at rest, each kind, taken with each of the models (0: none)')
    parser.add_argument('--table', default='hockey/table.yaml')
    parser.add_argument('--urdf', default='hockey/humanoid.urdf')
    parser.add_argument('--agent', default='hockey/agent.yaml',
                        help='the agent parameter file (selector and controllers), as the nodes read it')
    args = parser.parse_args(argv)
    if args.games < 1 or args.game_s <= 0:
        parser.error('--games must be at least 1 and --game-s positive')
    out = sys.stdout
    players = ['learned', 'exact'] if args.models == 'both' else [args.models]
    try:
        table_path = resolve_config_path(args.table)
        table = load_table(table_path)
        PrimitiveDatabase(args.database, task='hockey', environment=Environment.of_file(table_path)).close()
        setup = Setup(database=args.database, agent_file=resolve_config_path(args.agent), table=table,
                       urdf=resolve_config_path(args.urdf),
                       params=PlayParams(duration_s=args.game_s, tally=True, plant=args.plant))
        agents = {name: _agent(setup, name) for name in players}  # a bad file is found here, before any game
    except (TableError, DatabaseError, SelectionError, OSError, ValueError) as error:
        print(f'hockey_experiment: {error}', file=sys.stderr)
        return 2
    started = time.perf_counter()
    runs = play_games(setup, players + ([] if args.no_baseline else ['baseline']), games=args.games, seed=args.seed,
                      jobs=args.jobs, out=out)
    baseline = runs.pop('baseline', None)
    _print_accuracy('in the games', {name: [s for r in results if r.robot is not None for s in r.robot.shots]
                                     for name, results in runs.items()}, out)
    if args.drills > 0:
        taken = {name: drill_shots(agent, args.drills, seed=args.seed, table=table, urdf=setup.urdf, plant=args.plant)
                 for name, agent in agents.items()}
        _print_accuracy(f'drills: {args.drills} of each kind at pucks at rest, the same for both models', taken, out)
    if baseline is not None:
        for name, results in runs.items():
            print(f'goal difference over the same {args.games} games: agent ({name} models) {_difference(results):+d}, '
                  f'baseline {_difference(baseline):+d}', file=out)
    wall = time.perf_counter() - started
    simulated = sum(r.duration_s for results in [*runs.values(), baseline or []] for r in results)
    print(f'{simulated:.0f} s of games simulated in {wall:.1f} s with the drills, {args.jobs} process(es): '
          f'{simulated / wall:.1f}x real time', file=out)
    return 0


if __name__ == '__main__':
    sys.exit(main())
