"""An agent composed in one process from the parameter file its nodes read, for any task.

``primitive_selector`` and the controller nodes build the same objects from a task's agent file
(the maze: ``config/maze/agent.yaml``) through ROS parameters; experiments and tests that play
games in one process (no graph) build them here from the same file, so both play with the same
weights, kernel, time limits and controller gains. What is task-specific comes in as the task's
kinds and a function making one kind's controller from the controllers' parameters.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

from lfo_msgs_py.paramfile import node_parameters
from lfo_primitives_ros.framework.database import PointSet
from lfo_primitives_ros.framework.executive import Executive, executive_params
from lfo_primitives_ros.framework.practice import LearningParams, ValueSelector, learning_params, practice_params
from lfo_primitives_ros.framework.selection import Reachability, Selector, selection_params
from lfo_primitives_ros.framework.stepping import AgentLoop, Controller

__all__ = ['Agent', 'agent_from_parameters']


@dataclass(frozen=True, kw_only=True)
class Agent:
    loop: AgentLoop
    learning: LearningParams
    """How ``practice_learner`` learns from this agent's play (its section of the file)."""

    @property
    def executive(self) -> Executive:
        return self.loop.executive


def _document(path: Path) -> Any:
    """The parsed parameter file; ValueError naming it if it is not YAML."""
    try:
        return yaml.safe_load(path.read_text())
    except yaml.YAMLError as error:
        raise ValueError(f'{path}: not valid YAML ({error})') from None


def agent_from_parameters(points: PointSet, path: Path, *, kinds: Sequence[str],
                          make_controller: Callable[[str, Mapping[str, Any]], Controller],
                          practising: bool = False, reachable: Reachability | None = None) -> Agent:
    """The agent a parameter file describes (the selector's section, and the controllers' ``/**``).

    ``make_controller(kind, values)`` is the task's: a controller of that kind from the values the
    file gives the controllers. ``practising`` selects by value (:class:`ValueSelector`, with its
    ``practice.*`` parameters) as ``primitive_selector`` does with ``practice.enabled``; otherwise by
    nearest neighbour, the observation-only agent. ``reachable`` is the task's test of which points a state
    may select from (its binding's ``make_reachability``; None: all). The same functions as the nodes' turn the values
    into parameters, so a value the file leaves out takes the same default here. Raises ValueError
    naming the file for one that lacks the selector's weights or is not YAML.
    """
    document = _document(path)
    selection = node_parameters(document, 'primitive_selector')
    if 'weights' not in selection:
        raise ValueError(f'{path}: no primitive_selector weights')
    params = selection_params(selection)
    selector = ValueSelector(points, params, practice_params(selection), reachable=reachable) if practising \
        else Selector(points, params, reachable=reachable)
    gains = node_parameters(document, '**')
    controllers = {kind: make_controller(kind, gains) for kind in kinds}
    return Agent(loop=AgentLoop(Executive(selector, executive_params(selection, kinds)), controllers),
                 learning=learning_params(node_parameters(document, 'practice_learner')))
