"""Primitive data for tests: small hand-made point sets, and the shipped demonstrations recognised once."""

from __future__ import annotations

import functools
import tempfile
from pathlib import Path

import numpy as np

from lfo_primitives_ros.bindings import load_task
from lfo_primitives_ros.framework.database import Environment, PointSet, PrimitiveDatabase
from lfo_primitives_ros.maze.layout import load_layout
from lfo_primitives_ros.nodes.recognize_demonstrations import BagRecognition, recognise_bag
from support.ros_graph import REPO_ROOT

LAYOUT_FILE = REPO_ROOT / 'config' / 'maze' / 'layouts' / 'serpentine.yaml'
LAYOUT = load_layout(LAYOUT_FILE)
BAGS = sorted((REPO_ROOT / 'bags' / 'maze').glob('demo_*'))
NARROW_BAGS = sorted((REPO_ROOT / 'bags' / 'maze_narrow').glob('demo_*'))
"""The second shipped layout's demonstrations (config/maze/layouts/narrow.yaml)."""
ENVIRONMENTS = {'maze': Environment.of_file(LAYOUT_FILE),
                'hockey': Environment.of_file(REPO_ROOT / 'config' / 'hockey' / 'table.yaml')}
"""What each task's databases are built for: its shipped layout or table, as the nodes' defaults name them."""


def empty_database(path: Path, task: str) -> None:
    """A new database of ``task`` with nothing in it yet, built for its shipped environment."""
    PrimitiveDatabase(path, create=True, task=task, environment=ENVIRONMENTS[task]).close()



def points(states: list[tuple[float, ...]], kinds: list[str], goals: list[dict[str, float]],
           values: list[float] | None = None) -> PointSet:
    """Points with ids 100, 101, ...; each point's value (cost-to-go, s) 10 unless given."""
    names = tuple(sorted(set(kinds)))
    return PointSet(ids=np.arange(100, 100 + len(states)), states=np.array(states, dtype=float),
                    kinds=np.array([names.index(k) for k in kinds], dtype=np.int32), kind_names=names,
                    sub_goals=tuple(goals), origins=('observed',) * len(states),
                    values=np.array(values if values is not None else [10.0] * len(states), dtype=float), revision=1)


@functools.cache
def recognised(bag: Path, layout: str = 'serpentine') -> BagRecognition:
    maze = load_task('maze')
    return recognise_bag(bag, maze, maze.make_recognizer({'layout': str(LAYOUT_FILE.with_name(f'{layout}.yaml'))}, True))


def write_observed(path: Path) -> int:
    """The shipped demonstrations' instances into a new database at ``path``; how many."""
    with PrimitiveDatabase(path, create=True, task='maze', environment=ENVIRONMENTS['maze']) as database:
        for bag in BAGS:
            for instance in recognised(bag).instances:
                database.add(instance)
        return database.count()


@functools.cache
def observed_points() -> PointSet:
    with tempfile.TemporaryDirectory() as folder:
        write_observed(Path(folder) / 'observed.db')
        with PrimitiveDatabase(Path(folder) / 'observed.db') as database:
            return database.snapshot()
