"""Decision time of primitive selection plus sub-goal generation, by database size.

    source scripts/env.sh && python benchmarks/selection.py

Random maze-like data (6-dimensional states, five kinds), the decision the selector makes at every
camera frame: the kind by the nearest point, the sub-goal by LWL over the 4 nearest of that kind
(``nearest``); and the practising agent's decision by value among the 8 nearest (``by value``).
Goal: under 0.2 ms at 10^4 points, under 1 ms at 10^6.
"""

from __future__ import annotations

import statistics
import time

import numpy as np

from lfo_primitives_ros.framework.database import PointSet
from lfo_primitives_ros.framework.practice import PracticeParams, ValueSelector
from lfo_primitives_ros.framework.selection import SelectionParams, Selector

KINDS = ('guide', 'leave_corner', 'roll_from_wall', 'roll_off_wall', 'roll_to_corner')


def main() -> None:
    rng = np.random.default_rng(0)
    params = SelectionParams(weights=(1.0, 1.0, 0.05, 0.05, 4.0, 4.0), alpha=2e3, n=4)
    print(f"{'points':>9}  {'selection':>9}  {'build s':>8}  {'median ms':>9}  {'p99 ms':>7}")
    for size in (10**3, 10**4, 10**5, 10**6):
        states = np.column_stack((rng.uniform(-0.13, 0.13, size), rng.uniform(-0.11, 0.11, size),
                                  rng.normal(0, 0.05, (size, 2)), rng.normal(0, 0.02, (size, 2))))
        points = PointSet(ids=np.arange(size), states=states, kinds=rng.integers(0, 5, size).astype(np.int32),
                          kind_names=KINDS, sub_goals=tuple({'vx': 0.0, 'vy': 0.0, 'tilt_x': 0.0}
                                                            for _ in range(size)),
                          origins=('observed',) * size, values=rng.uniform(0.0, 30.0, size), revision=0)
        for name, make in (('nearest', Selector), ('by value', ValueSelector)):
            started = time.perf_counter()
            selector = make(points, params) if make is Selector else make(points, params, PracticeParams())
            build = time.perf_counter() - started
            times = []
            for query in states[rng.integers(0, size, 3000)] + rng.normal(0, 0.005, (3000, 6)):
                started = time.perf_counter()
                selector.decide(query)
                times.append((time.perf_counter() - started) * 1e3)
            times.sort()
            print(f'{size:>9}  {name:>9}  {build:>8.2f}  {statistics.median(times):>9.3f}'
                  f'  {times[int(0.99 * (len(times) - 1))]:>7.3f}')

if __name__ == '__main__':
    main()
