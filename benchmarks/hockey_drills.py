"""Speed of the hockey shot drills in one process (one core): drills per second and simulated seconds per second.

    source scripts/env.sh && python benchmarks/hockey_drills.py [--drills 10] [--seed 0] [--models exact] [--profile 15]

The shot controllers of ``config/hockey/agent.yaml`` (with the simulator's exact environment models, or with
those learned from ``--database``'s samples) take ``--drills`` straight and as many bank shots of
:func:`~lfo_sim_bridge.hockey.drills.drills` on the kinematic plant, as the practice harness takes its
thousands. The first drill pays what a process computes once (the arm's model and reach); it is timed
apart. Then every drill's time and simulated time (from t = 0 to the last camera frame) give drills
per second and simulated seconds per second of this process's CPU time (one core: the wall time beside it
depends on what else the machine runs); each kind's mean and median absolute error on the
person's goal line say whether a change of speed changed the shots. ``--profile N``: the drills again under
cProfile, its N most costly functions by own time and by cumulative time.
"""

from __future__ import annotations

import argparse
import cProfile
import pstats
import statistics
import time
from pathlib import Path

import yaml

from lfo_msgs_py.paramfile import node_parameters
from lfo_primitives_ros.framework.database import PrimitiveDatabase
from lfo_primitives_ros.framework.stepping import Controller
from lfo_primitives_ros.hockey.controllers import controller_maker
from lfo_primitives_ros.hockey.models import EnvironmentModels, ExactModels, LearnedModels
from lfo_primitives_ros.hockey.table import load_table
from lfo_primitives_ros.hockey.task import SHOT_KINDS
from lfo_sim_bridge.hockey.cell import Snapshot
from lfo_sim_bridge.hockey.drills import Drill, drills, shot_drill
from lfo_sim_bridge.hockey.experiment import driver_reach, shot_accuracy
from lfo_sim_bridge.hockey.tally import RobotShot

ROOT = Path(__file__).resolve().parents[1]
CONFIG = ROOT / 'config' / 'hockey'
TABLE = load_table(CONFIG / 'table.yaml')
URDF = CONFIG / 'humanoid.urdf'


def shot_controllers(models: str, database: Path) -> dict[str, Controller]:
    """The agent's shot controllers as its parameter file makes them (the database is read for learned models only)."""
    if models == 'learned':
        with PrimitiveDatabase(database, task='hockey') as db:
            made: EnvironmentModels = LearnedModels.from_database(db)
    else:
        made = ExactModels(TABLE)
    gains = node_parameters(yaml.safe_load((CONFIG / 'agent.yaml').read_text()), '**')
    make = controller_maker(TABLE, made, driver_reach(URDF))
    return {kind: make(kind, gains) for kind in SHOT_KINDS}


def take(controllers: dict[str, Controller], drill: Drill) -> tuple[RobotShot | None, float, float, float]:
    """One drill: its shot, CPU seconds of this process, wall seconds, simulated seconds."""
    last: list[float] = [0.0]

    def observe(snapshot: Snapshot) -> None:
        last[0] = snapshot.time_s

    cpu, wall = time.process_time(), time.perf_counter()
    shot = shot_drill(drill, controllers[drill.kind], table=TABLE, urdf=URDF, observer=observe)
    return shot, time.process_time() - cpu, time.perf_counter() - wall, last[0]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--drills', type=int, default=10, help='drills of each kind')
    parser.add_argument('--seed', type=int, default=0)
    parser.add_argument('--models', choices=('exact', 'learned'), default='exact')
    parser.add_argument('--database', type=Path, default=ROOT / 'var' / 'hockey' / 'observed.db')
    parser.add_argument('--profile', type=int, default=15, help='functions in the profile summary (0: no profile)')
    parser.add_argument('--each', action='store_true', help='a line per drill (its crossing, error, times)')
    args = parser.parse_args()
    controllers = shot_controllers(args.models, args.database)
    taken = drills(args.drills, seed=args.seed)
    start = time.perf_counter()
    first = take(controllers, taken[0])
    print(f'first drill, with what a process computes once: {time.perf_counter() - start:.2f} s wall')
    runs = [first] + [take(controllers, drill) for drill in taken[1:]]
    cpus, walls, simulated = ([r[i] for r in runs[1:]] for i in (1, 2, 3))
    if cpus:
        print(f'{len(cpus)} drills after it: {sum(cpus):.2f} s CPU ({sum(walls):.2f} s wall), {sum(simulated):.1f} s '
              f'simulated; per drill: median {statistics.median(cpus) * 1e3:.1f} ms CPU, {statistics.fmean(simulated):.2f} s '
              f'simulated; per core: {len(cpus) / sum(cpus):.1f} drills/s, {sum(simulated) / sum(cpus):.1f}x real time')
    shots = [r[0] for r in runs]
    if args.each:
        for drill, (shot, cpu, _, sim) in zip(taken, runs, strict=True):
            error = 'not struck' if shot is None else 'no crossing' if shot.error_m is None else f'{shot.error_m * 100:+.2f} cm'
            print(f'  seed {drill.seed:>6} {drill.kind:>14} target {drill.sub_goal["target_y"]:+.3f} m: {error:>11} '
                  f'({shot.outcome if shot else "-"}), {cpu * 1e3:.1f} ms CPU, {sim:.2f} s simulated')
    print(f"shot errors ({args.models} models, seed {args.seed}): |crossing - target| on the person's goal line")
    for kind, accuracy in shot_accuracy([s for s in shots if s is not None]).items():
        print(f'  {kind:>14}: {accuracy.shots} struck of {args.drills}, {len(accuracy.errors_m)} crossed, '
              f'mean {accuracy.mean_abs_m * 100:.2f} cm, median {accuracy.median_abs_m * 100:.2f} cm')
    if args.profile > 0:
        profile = cProfile.Profile()
        profile.runcall(lambda: [take(controllers, drill) for drill in taken])
        stats = pstats.Stats(profile)
        stats.strip_dirs().sort_stats('tottime').print_stats(args.profile)
        stats.sort_stats('cumulative').print_stats(args.profile)


if __name__ == '__main__':
    main()
