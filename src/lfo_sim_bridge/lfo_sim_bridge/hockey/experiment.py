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

Exit code 2 with the file named when the database or the parameter file cannot be used.
"""

from __future__ import annotations

import argparse
import bisect
import math
import statistics
import sys
import time
from collections import Counter
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TextIO

from lfo_msgs_py.config import resolve_config_path
from lfo_msgs_py.values import PaddlePoint, PaddleTrajectory
from lfo_primitives_ros.framework.agent import Agent, agent_from_parameters
from lfo_primitives_ros.framework.database import DatabaseError, PointSet, PrimitiveDatabase
from lfo_primitives_ros.framework.selection import SelectionError
from lfo_primitives_ros.framework.stepping import AgentLoop
from lfo_primitives_ros.hockey.arm_driver import ArmDriverParams, Workspace
from lfo_primitives_ros.hockey.controllers import controller_maker
from lfo_primitives_ros.hockey.models import EnvironmentModels, ExactModels, LearnedModels
from lfo_primitives_ros.hockey.puck_model import PuckBelief
from lfo_primitives_ros.hockey.table import Table, TableError, load_table
from lfo_primitives_ros.hockey.task import KINDS, SHOT_KINDS, Observation
from lfo_sim_bridge.hockey.in_process import arm_model
from lfo_sim_bridge.hockey.play import GameResult, PlayParams, RobotPlayer, play_game
from lfo_sim_bridge.hockey.tally import RobotShot

__all__ = ['Accuracy', 'AgentRobot', 'hockey_agent', 'main', 'play_games', 'shot_accuracy']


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


def hockey_agent(points: PointSet, table: Table, path: Path, models: EnvironmentModels, urdf: str | Path,
                 driver: ArmDriverParams | None = None) -> Agent:
    """The hockey agent its parameter file describes, planning with ``models`` inside the driver's reach."""
    driver = driver or ArmDriverParams()
    _, kinematics, reachability = arm_model(str(urdf), driver)
    reach = Workspace(driver, kinematics, reachability)
    return agent_from_parameters(points, path, kinds=KINDS, make_controller=controller_maker(table, models, reach))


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


def play_games(robot: str, make_player: type[AgentRobot] | None, agent: Agent | None, *, table: Table, urdf: str | Path,
               games: int, seed: int, params: PlayParams, out: TextIO) -> list[GameResult]:
    """``games`` seeded games of one robot player (the agent, or the baseline without one), a row per game and the total."""
    print(f'{robot} against the person ({params.duration_s:g} s games); shots are the robot\'s, by what it was doing',
          file=out)
    print(_HEADER, file=out, flush=True)
    results = []
    for i in range(games):
        player: RobotPlayer | None = None
        if agent is not None and make_player is not None:
            agent.loop.reset(0)
            player = make_player(agent.loop)
        result = play_game(seed + i, params, table=table, urdf=urdf, robot=player)
        results.append(result)
        print(_row(str(i + 1), str(seed + i), [result]) + f'   ({result.wall_s:.1f} s wall)', file=out, flush=True)
    print(_row('total', '', results) + f'   goal difference {_difference(results):+d}', file=out, flush=True)
    return results


def _difference(results: Sequence[GameResult]) -> int:
    return sum(r.score['robot'] - r.score['person'] for r in results)


def _print_accuracy(runs: dict[str, list[GameResult]], out: TextIO) -> None:
    print('shot accuracy: |crossing - target| on the person\'s goal line (m)', file=out)
    print(f"{'models':>8} {'kind':>14} {'shots':>6} {'measured':>9} {'mean':>7} {'median':>7}", file=out)
    for name, results in runs.items():
        shots = [s for r in results if r.robot is not None for s in r.robot.shots]
        for kind, accuracy in shot_accuracy(shots).items():
            print(f'{name:>8} {kind:>14} {accuracy.shots:>6} {len(accuracy.errors_m):>9} {accuracy.mean_abs_m:>7.3f} '
                  f'{accuracy.median_abs_m:>7.3f}', file=out)


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog='hockey_experiment', description=__doc__.split('\n\n')[0])
    parser.add_argument('--database', type=Path, required=True, help='the primitive database the agent selects from')
    parser.add_argument('--games', type=int, default=10)
    parser.add_argument('--game-s', type=float, default=60.0, help='simulated seconds of play per game')
    parser.add_argument('--seed', type=int, default=0)
    parser.add_argument('--models', choices=('learned', 'exact', 'both'), default='both',
                        help="the agent's environment models: learned from the database's samples, the simulator's, or both")
    parser.add_argument('--no-baseline', action='store_true', help='do not play the baseline on the same seeds')
    parser.add_argument('--table', default='hockey/table.yaml')
    parser.add_argument('--urdf', default='hockey/humanoid.urdf')
    parser.add_argument('--agent', default='hockey/agent.yaml',
                        help='the agent parameter file (selector and controllers), as the nodes read it')
    args = parser.parse_args(argv)
    if args.games < 1 or args.game_s <= 0:
        parser.error('--games must be at least 1 and --game-s positive')
    out = sys.stdout
    try:
        table = load_table(resolve_config_path(args.table))
        urdf = resolve_config_path(args.urdf)
        agent_file = resolve_config_path(args.agent)
        with PrimitiveDatabase(args.database) as database:
            points = database.snapshot()
            learned = LearnedModels.from_database(database) if args.models != 'exact' else None
        models: dict[str, EnvironmentModels] = {}
        if learned is not None:
            models['learned'] = learned
        if args.models != 'learned':
            models['exact'] = ExactModels(table)
        agents = {name: hockey_agent(points, table, agent_file, m, urdf) for name, m in models.items()}
    except (TableError, DatabaseError, SelectionError, OSError, ValueError) as error:
        print(f'hockey_experiment: {error}', file=sys.stderr)
        return 2
    params = PlayParams(duration_s=args.game_s, tally=True)
    started = time.perf_counter()
    runs: dict[str, list[GameResult]] = {}
    for name, agent in agents.items():
        runs[name] = play_games(f'agent ({name} models)', AgentRobot, agent, table=table, urdf=urdf, games=args.games,
                                seed=args.seed, params=params, out=out)
    baseline = None
    if not args.no_baseline:
        baseline = play_games('baseline', None, None, table=table, urdf=urdf, games=args.games, seed=args.seed,
                              params=params, out=out)
    _print_accuracy(runs, out)
    if baseline is not None:
        for name, results in runs.items():
            print(f'goal difference over the same {args.games} games: agent ({name}) {_difference(results):+d}, '
                  f'baseline {_difference(baseline):+d}', file=out)
    wall = time.perf_counter() - started
    simulated = sum(r.duration_s for results in [*runs.values(), baseline or []] for r in results)
    print(f'{simulated:.0f} s simulated in {wall:.1f} s ({simulated / wall:.1f}x real time)', file=out)
    return 0


if __name__ == '__main__':
    sys.exit(main())
