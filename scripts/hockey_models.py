"""What the environment models learned from a hockey primitive database say, against the simulator's exact ones.

    source scripts/env.sh && python scripts/hockey_models.py --database var/hockey/observed.db [--hold-out 4]

For each of the three models (``hockey.task.MODELS``): how many samples the database holds and of what
origin; every ``--hold-out``-th sample is held out, the rest learned from (``LearnedModels``), and on the
held-out ones the table gives, per output, the RMS of learned minus exact (how far the learned model is from
the simulator's identified dynamics), of outcome minus exact (the noise of play and of observation, as the
exact model sees it) and of outcome minus learned; and the share of held-out queries that were far.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from lfo_msgs_py.config import resolve_config_path
from lfo_primitives_ros.framework.database import ModelData, PrimitiveDatabase
from lfo_primitives_ros.hockey import task
from lfo_primitives_ros.hockey.models import ExactModels, LearnedModels
from lfo_primitives_ros.hockey.table import load_table


class _Part:
    def __init__(self, inputs: np.ndarray, outputs: np.ndarray) -> None:
        self.inputs, self.outputs = inputs, outputs


def _split(data: ModelData, every: int) -> tuple[_Part, _Part]:
    held = np.arange(len(data)) % every == 0
    return _Part(data.inputs[~held], data.outputs[~held]), _Part(data.inputs[held], data.outputs[held])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--database', type=Path, required=True)
    parser.add_argument('--table', type=Path, default=None, help='the table file (default: the shipped one)')
    parser.add_argument('--hold-out', type=int, default=4, help='hold out every n-th sample (default 4)')
    args = parser.parse_args()
    database = PrimitiveDatabase(args.database, task='hockey')
    exact = ExactModels(load_table(args.table or resolve_config_path('hockey/table.yaml')))
    data = {name: database.samples(name) for name in task.MODELS}
    for name, d in data.items():
        if len(d) < 2 * args.hold_out:
            raise SystemExit(f'{args.database}: {len(d)} samples of {name}, too few to hold {args.hold_out}-th ones out')
    parts = {name: _split(d, args.hold_out) for name, d in data.items()}
    learned = LearnedModels.from_data({name: train for name, (train, _) in parts.items()})
    answer = {'paddle_impact': (exact.impact, learned.impact), 'rim_impact': (exact.rim, learned.rim),
              'free_motion': (exact.deceleration, learned.deceleration)}
    print(f"{'model':<14} {'output':<13} {'samples':>8} {'held':>5} {'learned-exact':>14} {'outcome-exact':>14} "
          f"{'outcome-learned':>16} {'far':>6}")
    for name, spec in task.MODELS.items():
        _, held = parts[name]
        exact_of, learned_of = answer[name]
        exact_values = np.array([exact_of(*x).value for x in held.inputs])
        predictions = [learned_of(*x) for x in held.inputs]
        learned_values = np.array([p.value for p in predictions])
        far = sum(p.far for p in predictions) / len(predictions)
        origins = ', '.join(f'{origin} {data[name].origins.count(origin)}' for origin in sorted(set(data[name].origins)))
        for k, output in enumerate(spec.outputs):
            def rms(a: np.ndarray, b: np.ndarray, k: int = k) -> float:
                return float(np.sqrt(np.mean((a[:, k] - b[:, k]) ** 2)))
            print(f'{name if k == 0 else "":<14} {output:<13} {len(data[name]) if k == 0 else "":>8} '
                  f'{len(held.inputs) if k == 0 else "":>5} {rms(learned_values, exact_values):>14.4f} '
                  f'{rms(held.outputs, exact_values):>14.4f} {rms(held.outputs, learned_values):>16.4f} '
                  f'{f"{far:.0%}" if k == 0 else "":>6}')
        print(f'{"":<14} ({origins})')


if __name__ == '__main__':
    main()
