"""What the live graph's stalls cost the maze agent: the harness's games with the commands held back at random.

    source scripts/env.sh && python benchmarks/command_stalls.py [--games 30] [--dynamics-noise 1]

A busy machine does not delay every command a little; now and then it holds a process back for a
tenth of a second or more (``live_vs_harness.py`` saw frame -> command p99 88 ms and max 369 ms at a
load of 10-23 on two cores), and meanwhile the board keeps the last tilt it was sent. Here the
in-process harness (``maze_experiment``'s games, the same agent and board) plays with such stalls:
after each camera frame, with probability ``p`` no command reaches the board for up to ``--stall-ms``
(uniform), a uniform delay of every command being the case p = 0. Printed per stall rate: falls,
stuck marbles, mean time and mean cost over the same seeds.
"""

from __future__ import annotations

import argparse
import random
import sys
from pathlib import Path

from live_vs_harness import harness

from lfo_primitives_ros.framework.stepping import AgentLoop, Observation, Step

ROOT = Path(__file__).resolve().parents[1]


class StallingLoop(AgentLoop):
    """The agent as it is, but after a camera frame it stalls with probability ``p``: no command for a while."""

    def __init__(self, loop: AgentLoop, *, p: float, longest_ns: int, seed: int) -> None:
        super().__init__(loop.executive, loop.controllers)
        self._p, self._longest_ns, self._rng = p, longest_ns, random.Random(seed)
        self._until_ns = -1

    def step(self, obs: Observation) -> Step:
        step = super().step(obs)
        if obs.stamp_ns >= self._until_ns and self._rng.random() < self._p:
            self._until_ns = obs.stamp_ns + round(self._rng.uniform(0, self._longest_ns))
        if obs.stamp_ns < self._until_ns:
            return Step(decision=step.decision, command=None, outcomes=step.outcomes)
        return step


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--games', type=int, default=30)
    parser.add_argument('--seed', type=int, default=0)
    parser.add_argument('--dynamics-noise', type=float, default=1.0)
    parser.add_argument('--rates', type=float, nargs='+', default=[0.0, 0.003, 0.01, 0.03],
                        help='stalls per camera frame')
    parser.add_argument('--stall-ms', type=float, default=200.0, help='the longest stall')
    parser.add_argument('--database', type=Path, default=ROOT / 'var' / 'maze' / 'observed.db')
    args = parser.parse_args()
    print(f'{args.games} games per rate, dynamics noise {args.dynamics_noise:g} m/s^2, stalls up to {args.stall_ms:g} ms')
    print(f"{'stalls per frame':>16} {'falls':>6} {'stuck':>6} {'mean time (s)':>14} {'mean cost (s)':>14}")
    for p in args.rates:
        records = harness(args.database, args.games, args.seed, args.dynamics_noise, loop=lambda loop, p=p: StallingLoop(
            loop, p=p, longest_ns=round(args.stall_ms * 1e6), seed=args.seed))
        n = len(records)
        print(f'{p:16.3f} {sum(r.falls for r in records):6d} {sum(r.stuck for r in records):6d} '
              f'{sum(r.time_s for r in records) / n:14.2f} {sum(r.cost_s for r in records) / n:14.2f}', flush=True)
    return 0


if __name__ == '__main__':
    sys.exit(main())
