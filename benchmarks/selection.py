"""Decision time of primitive selection plus sub-goal generation, by database size.

    source scripts/env.sh && python benchmarks/selection.py

Random maze-like data (6-dimensional states, five kinds), the decision the selector makes at every
camera frame: the kind by the nearest point, the sub-goal by LWL over the 4 nearest of that kind
(``nearest``); and the practising agent's decision by value among the 8 nearest (``by value``).
Each also as the maze agent decides, from no point across a wall of the shipped layout and none whose
sub-goal (a random place on the board) lies over a hole from the query (``+ board``:
:class:`~lfo_primitives_ros.maze.task.BoardSight`). The random points lie anywhere on the board clear of
its walls, so more of the nearest are unusable than in play, where they lie along the demonstrated
path: the searches for usable points go deeper here than they do in a game.
Goal: under 0.2 ms at 10^4 points, under 1 ms at 10^6.
"""

from __future__ import annotations

import statistics
import time

import numpy as np

from lfo_msgs_py.config import resolve_config_path
from lfo_primitives_ros.framework.database import PointSet
from lfo_primitives_ros.framework.practice import PracticeParams, ValueSelector
from lfo_primitives_ros.framework.selection import SelectionParams, Selector
from lfo_primitives_ros.maze.layout import Layout, load_layout
from lfo_primitives_ros.maze.task import BoardSight

KINDS = ('guide', 'leave_corner', 'roll_from_wall', 'roll_off_wall', 'roll_to_corner')


def _free_positions(layout: Layout, rng: np.random.Generator, size: int) -> np.ndarray:
    """``size`` marble positions on the board clear of every wall: where a marble can be seen."""
    bounds = np.array([(w.x_min, w.y_min, w.x_max, w.y_max) for w in layout.walls])
    found = np.empty((0, 2))
    while len(found) < size:
        xy = np.column_stack((rng.uniform(-0.13, 0.13, size), rng.uniform(-0.11, 0.11, size)))
        gap = np.maximum(np.maximum(bounds[:, :2] - xy[:, None], xy[:, None] - bounds[:, 2:]), 0.0)  # N x W x 2
        found = np.concatenate((found, xy[np.hypot(gap[..., 0], gap[..., 1]).min(axis=1) >= layout.marble_radius]))
    return found[:size]


def main() -> None:
    rng = np.random.default_rng(0)
    params = SelectionParams(weights=(1.0, 1.0, 0.05, 0.05, 4.0, 4.0), alpha=2e3, n=4)
    layout = load_layout(resolve_config_path('maze/layouts/serpentine.yaml'))
    board = BoardSight(layout)
    print(f"{'points':>9}  {'selection':>17}  {'build s':>8}  {'median ms':>9}  {'p99 ms':>7}")
    for size in (10**3, 10**4, 10**5, 10**6):
        states = np.column_stack((_free_positions(layout, rng, size), rng.normal(0, 0.05, (size, 2)),
                                  rng.normal(0, 0.02, (size, 2))))
        points = PointSet(ids=np.arange(size), states=states, kinds=rng.integers(0, 5, size).astype(np.int32),
                          kind_names=KINDS, sub_goals=tuple({'x': x, 'y': y}
                                                            for x, y in _free_positions(layout, rng, size).tolist()),
                          origins=('observed',) * size, values=rng.uniform(0.0, 30.0, size), revision=0)
        for name, make, reachable in (('nearest', Selector, None), ('by value', ValueSelector, None),
                                      ('nearest + board', Selector, board), ('by value + board', ValueSelector, board)):
            started = time.perf_counter()
            selector = make(points, params, reachable=reachable) if make is Selector else \
                make(points, params, PracticeParams(), reachable=reachable)
            build = time.perf_counter() - started
            times = []
            for query in states[rng.integers(0, size, 3000)] + rng.normal(0, 0.005, (3000, 6)):
                started = time.perf_counter()
                selector.decide(query)
                times.append((time.perf_counter() - started) * 1e3)
            times.sort()
            print(f'{size:>9}  {name:>17}  {build:>8.2f}  {statistics.median(times):>9.3f}'
                  f'  {times[int(0.99 * (len(times) - 1))]:>7.3f}')

if __name__ == '__main__':
    main()
