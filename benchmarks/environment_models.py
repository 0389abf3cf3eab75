"""Query time of the learned environment models and of what action generation computes from them.

    source scripts/env.sh && python benchmarks/environment_models.py

A controller queries the models several times per 60 Hz frame: a LocalModel query (k-d tree of the 48
nearest, a weighted linear fit) by number of points and inputs; then, with the hockey models learned from
samples of the exact ones plus the simulator's noise (2000 impacts, 1000 rim hits, 2000 free-motion
points), a 2 s path prediction, the impact's inversion and a bank-shot aim, against the exact models.
CPU time per call (``time.process_time``, so other processes on the machine count less), median and p99.
"""

from __future__ import annotations

import math
import statistics
import time
from collections.abc import Callable

import numpy as np

from lfo_msgs_py.config import resolve_config_path
from lfo_primitives_ros.framework.models import LocalModel
from lfo_primitives_ros.hockey.models import (
    EnvironmentModels,
    ExactModels,
    LearnedModels,
    aim_shot,
    paddle_velocity_for,
    predict_path,
)
from lfo_primitives_ros.hockey.puck_model import PuckBelief
from lfo_primitives_ros.hockey.table import load_table


def _cpu_times_us(call: Callable[[int], object], count: int) -> tuple[float, float]:
    times = []
    for k in range(count):
        started = time.process_time()
        call(k)
        times.append((time.process_time() - started) * 1e6)
    times.sort()
    return statistics.median(times), times[int(0.99 * (len(times) - 1))]


class _Arrays:
    def __init__(self, inputs: np.ndarray, outputs: np.ndarray) -> None:
        self.inputs, self.outputs = inputs, outputs


def _noisy_samples(exact: ExactModels, rng: np.random.Generator) -> dict[str, _Arrays]:
    """Samples of the exact models with 2 % noise on every output (the simulator's restitution jitter)."""
    impacts = np.column_stack([rng.uniform(-2, 1, 2000), rng.uniform(-1.5, 1.5, 2000), rng.uniform(0.3, 3, 2000),
                               rng.uniform(-1, 1, 2000)])
    rims = np.column_stack([rng.uniform(0.3, 4, 1000), rng.uniform(0.05, 1.55, 1000)])
    speeds = rng.uniform(0.05, 4, (2000, 1))
    data = {}
    for name, inputs, model in (('paddle_impact', impacts, exact.impact), ('rim_impact', rims, exact.rim),
                                ('free_motion', speeds, exact.deceleration)):
        outputs = np.array([model(*x).value for x in inputs])
        data[name] = _Arrays(inputs, outputs * (1 + rng.normal(0, 0.02, outputs.shape)))
    return data


def main() -> None:
    rng = np.random.default_rng(0)
    print('LocalModel.predict, us of CPU per query')
    print(f"{'points':>7}  {'inputs':>6}  {'median':>7}  {'p99':>7}")
    for size in (1000, 3000, 10000):
        for inputs in (1, 2, 4):
            x = rng.uniform(-2, 2, (size, inputs))
            model = LocalModel(x, np.column_stack([x.sum(axis=1), np.sin(x[:, 0])]), scales=(0.5,) * inputs)
            queries = x[rng.integers(0, size, 2000)] + rng.normal(0, 0.05, (2000, inputs))
            median, p99 = _cpu_times_us(lambda k, m=model, q=queries: m.predict(q[k]), len(queries))
            print(f'{size:>7}  {inputs:>6}  {median:>7.1f}  {p99:>7.1f}')

    table = load_table(resolve_config_path('hockey/table.yaml'))
    exact = ExactModels(table)
    learned = LearnedModels.from_data(_noisy_samples(exact, rng))
    pucks = [PuckBelief(rng.uniform(-0.8, 0.0), rng.uniform(-0.4, 0.4), *(rng.uniform(0.5, 3.0) * np.array(
        [math.cos(a), math.sin(a)]))) for a in rng.uniform(-1.2, 1.2, 200)]
    print('\nhockey, us of CPU per call')
    print(f"{'call':<34}  {'models':>7}  {'median':>8}  {'p99':>8}")
    models: tuple[tuple[str, EnvironmentModels], ...] = (('exact', exact), ('learned', learned))
    for name, m in models:
        calls: dict[str, Callable[[int], object]] = {
            'predict_path (2 s) + crossing': lambda k, m=m: predict_path(m, pucks[k], table=table, horizon_s=2.0).crossing(
                -table.length / 2),
            'paddle_velocity_for': lambda k, m=m: paddle_velocity_for(m, puck_velocity=(-pucks[k].vx, -pucks[k].vy),
                                                                       wanted_out=(2.5, 0.3 * math.sin(k))),
            'aim_shot (bank)': lambda k, m=m: aim_shot(m, table=table, start=(-0.6, pucks[k].y / 2),
                                                      target=(table.length / 2, 0.0), speed=3.0, rim=1 if k % 2 else -1),
        }
        for call, run in calls.items():
            median, p99 = _cpu_times_us(run, len(pucks))
            print(f'{call:<34}  {name:>7}  {median:>8.0f}  {p99:>8.0f}')


if __name__ == '__main__':
    main()
