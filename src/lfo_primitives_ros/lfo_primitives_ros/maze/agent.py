"""The maze agent composed in one process from the parameter file its nodes read.

``primitive_selector`` and ``primitive_controllers`` build the same objects from
``config/maze/agent.yaml`` through ROS parameters; experiments and tests that play games in one
process (no graph) build them here from the same file, so both play with the same weights,
kernel, time limits and controller gains.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import yaml

from lfo_msgs_py.paramfile import node_parameters
from lfo_primitives_ros.framework.database import PointSet
from lfo_primitives_ros.framework.executive import Executive, ExecutiveParams
from lfo_primitives_ros.framework.selection import SelectionParams, Selector
from lfo_primitives_ros.maze.controllers import ControllerParams, PrimitiveController
from lfo_primitives_ros.maze.layout import Layout
from lfo_primitives_ros.maze.task import KINDS, ContactParams

__all__ = ['MazeAgent', 'agent_from_parameters']


@dataclass(frozen=True, kw_only=True)
class MazeAgent:
    executive: Executive
    controllers: dict[str, PrimitiveController]


def agent_from_parameters(points: PointSet, layout: Layout, path: Path) -> MazeAgent:
    """The agent a parameter file describes (the selector's section, and the controllers' ``/**``).

    Raises ValueError naming the file for one that lacks the selector's weights or is not YAML.
    """
    try:
        document = yaml.safe_load(path.read_text())
    except yaml.YAMLError as error:
        raise ValueError(f'{path}: not valid YAML ({error})') from None
    selection = node_parameters(document, 'primitive_selector')
    control = node_parameters(document, '**')
    if 'weights' not in selection:
        raise ValueError(f'{path}: no primitive_selector weights')
    defaults = ControllerParams()
    selector = Selector(points, SelectionParams(weights=tuple(selection['weights']), alpha=selection.get('alpha', 1e4),
                                                n=selection.get('n', 2), vote=selection.get('vote', 1)))
    limits = {kind: selection[f'time_limit_s.{kind}'] for kind in KINDS if f'time_limit_s.{kind}' in selection}
    executive = Executive(selector, ExecutiveParams(time_limits_s=limits,
                                                    preempt_on_new_kind=selection.get('preempt_on_new_kind', False)))
    params = ControllerParams(max_tilt=control.get('max_tilt', defaults.max_tilt),
                              velocity_gain=control.get('velocity_gain', defaults.velocity_gain),
                              press=control.get('press', defaults.press))
    return MazeAgent(executive=executive,
                     controllers={kind: PrimitiveController(kind, layout, params, ContactParams()) for kind in KINDS})
