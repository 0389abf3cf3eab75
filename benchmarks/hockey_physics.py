"""Speed of the hockey table's physics (MuJoCo) in one process, without rendering, as a multiple of real time.

    source scripts/env.sh && python benchmarks/hockey_physics.py [--seconds 30] [--repeats 5]

1. The whole model with the arm's dynamics, as the simulator drives it: the humanoid's nine joint servos get
   new set-points every 2 ms and their joint state is read back every 2 ms (500 Hz, the joint controller's
   rate; the arm sweeps the paddle over the robot's half), the person's mallet a new target every 2 ms, the
   puck in play bouncing off rims and mallets, the rules judging every 2 ms; with the table file's noise.
2. A bare puck (no humanoid): the table, the puck bouncing around and the person's mallet held still.
Each runs ``--repeats`` times for ``--seconds`` simulated seconds in all; it prints simulated seconds per wall
second (the goal is at least 100x with the arm) and 1 ms steps per second, of the median and of the fastest
repeat: this machine's two cores are shared, so the median says what a run gets now, the fastest what the
code costs when the core is least taken.
"""

from __future__ import annotations

import argparse
import math
import time
from pathlib import Path

import numpy as np

from lfo_primitives_ros.hockey.table import load_table
from lfo_sim_bridge.hockey.physics import TIMESTEP_S, HockeyPhysics
from lfo_sim_bridge.hockey.rules import HockeyRules

ROOT = Path(__file__).resolve().parents[1]
TABLE = load_table(ROOT / 'config' / 'hockey' / 'table.yaml')
READY = np.array([0.0, 0.742, -0.193, 0.015, 0.586, -1.364, -0.094, -0.037, 0.422])
"""The paddle flat on the surface at (-0.75, 0) (see test/lfo_sim_bridge/hockey/test_physics.py)."""
SWING = np.array([0.3, 0.2, 0.15, 0.1, 0.2, 0.2, 0.1, 0.1, 0.1])


def with_arm(seconds: float) -> tuple[float, int]:
    physics = HockeyPhysics(TABLE, urdf=ROOT / 'config' / 'hockey' / 'humanoid.urdf', seed=1)
    rules = HockeyRules(TABLE)
    physics.set_joint_positions(READY)
    physics.place_puck(0.3, 0.1, -2.5, 1.2)
    ticks = round(seconds / 0.002)
    contacts = 0
    wall = time.perf_counter()
    for k in range(ticks):
        t = k * 0.002
        phase = 2 * math.pi * 0.5 * t
        physics.set_joint_targets(READY + SWING * math.sin(phase), SWING * math.pi * math.cos(phase))
        physics.set_person_paddle_target(0.7, 0.3 * math.sin(phase), 0.0, 0.3 * math.pi * math.cos(phase))
        physics.step(0.002)
        physics.joint_state()
        for event in rules.update(physics.time_s, physics.puck()):
            if event.kind.value == 'served':
                physics.place_puck(event.x, event.y, 3.0 if event.x < 0 else -3.0, 1.5)
        contacts += len(physics.contacts_since_last())
    return time.perf_counter() - wall, contacts


def bare_puck(seconds: float) -> tuple[float, int]:
    physics = HockeyPhysics(TABLE, urdf=None, seed=1)
    physics.set_person_paddle_target(0.7, 0.0)
    physics.place_puck(0.3, 0.1, -3.0, 1.7)
    contacts = 0
    wall = time.perf_counter()
    for _ in range(round(seconds / 0.1)):
        physics.step(0.1)
        contacts += len(physics.contacts_since_last())
        if math.hypot(physics.puck().vx, physics.puck().vy) < 0.5 or not TABLE.on_table(physics.puck().x, physics.puck().y):
            physics.place_puck(0.0, 0.0, -3.0, 1.7)
    return time.perf_counter() - wall, contacts


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument('--seconds', type=float, default=30.0, help='simulated seconds per measurement, over all repeats')
    parser.add_argument('--repeats', type=int, default=5, help='runs per measurement')
    args = parser.parse_args()
    seconds = args.seconds / args.repeats
    steps = round(seconds / TIMESTEP_S)
    print(f'{"model":<52} {"sim s":>6} {"x real time":>18} {"steps/s":>16} {"impacts":>8}')
    print(f'{"":<52} {"":>6} {"median":>8} {"best":>9} {"median":>8} {"best":>7}')
    for label, run in (('humanoid arm (9 servos at 500 Hz) + puck + mallets', with_arm), ('bare puck', bare_puck)):
        runs = [run(seconds) for _ in range(args.repeats)]
        walls = sorted(wall for wall, _ in runs)
        median, best = walls[len(walls) // 2], walls[0]
        contacts = sum(c for _, c in runs)
        print(f'{label:<52} {args.seconds:>6.1f} {seconds / median:>8.0f} {seconds / best:>9.0f} '
              f'{steps / median:>8.0f} {steps / best:>7.0f} {contacts:>8}')


if __name__ == '__main__':
    main()
