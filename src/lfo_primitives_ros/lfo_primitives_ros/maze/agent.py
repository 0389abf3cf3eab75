"""The maze agent composed in one process from the parameter file its nodes read.

``primitive_selector`` and ``primitive_controllers`` build the same objects from
``config/maze/agent.yaml`` through ROS parameters; experiments and tests that play games in one
process (no graph) build them here from the same file, so both play with the same weights,
kernel, time limits and controller gains.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

from lfo_msgs_py.paramfile import node_parameters
from lfo_primitives_ros.framework.database import PointSet
from lfo_primitives_ros.framework.executive import Executive, executive_params
from lfo_primitives_ros.framework.practice import LearningParams, ValueSelector, learning_params, practice_params
from lfo_primitives_ros.framework.selection import Selector, selection_params
from lfo_primitives_ros.maze.controllers import PrimitiveController, controller_params
from lfo_primitives_ros.maze.layout import Layout
from lfo_primitives_ros.maze.task import KINDS, ContactParams

__all__ = ['MazeAgent', 'agent_from_parameters']


@dataclass(frozen=True, kw_only=True)
class MazeAgent:
    executive: Executive
    controllers: dict[str, PrimitiveController]
    learning: LearningParams
    """How ``practice_learner`` learns from this agent's play (its section of the file)."""


def _document(path: Path) -> Any:
    """The parsed parameter file; ValueError naming it if it is not YAML."""
    try:
        return yaml.safe_load(path.read_text())
    except yaml.YAMLError as error:
        raise ValueError(f'{path}: not valid YAML ({error})') from None


def agent_from_parameters(points: PointSet, layout: Layout, path: Path, *, practising: bool = False) -> MazeAgent:
    """The agent a parameter file describes (the selector's section, and the controllers' ``/**``).

    ``practising`` selects by value (:class:`ValueSelector`, with its ``practice.*`` parameters) as
    ``primitive_selector`` does with ``practice.enabled``; otherwise by nearest neighbour, the
    observation-only agent. The same functions as the nodes' turn the values into parameters, so a
    value the file leaves out takes the same default here. Raises ValueError naming the file for
    one that lacks the selector's weights or is not YAML.
    """
    document = _document(path)
    selection = node_parameters(document, 'primitive_selector')
    if 'weights' not in selection:
        raise ValueError(f'{path}: no primitive_selector weights')
    params = selection_params(selection)
    selector = ValueSelector(points, params, practice_params(selection)) if practising else Selector(points, params)
    gains = controller_params(node_parameters(document, '**'))
    return MazeAgent(executive=Executive(selector, executive_params(selection, KINDS)),
                     controllers={kind: PrimitiveController(kind, layout, gains, ContactParams()) for kind in KINDS},
                     learning=learning_params(node_parameters(document, 'practice_learner')))
