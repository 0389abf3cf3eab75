"""The maze as a person watching it sees it: the layout, the marble and what the agent intends, as shapes.

``scene_markers`` publishes these (through :func:`lfo_msgs_py.codecs.shapes_to_marker_array`) for
RViz or Foxglove, in the ``board`` frame, metres, z up from the playing surface:

- the layout, once: the board, every wall as a block, every hole and the goal as a disc, the start,
  and the reference path that progress is measured along;
- the marble where vision last saw it, with an arrow of its velocity (its length the distance
  covered in :data:`VELOCITY_ARROW_S`);
- the active primitive: its name, and its sub-goal drawn from that kind's keys
  (:data:`~lfo_primitives_ros.maze.task.SUB_GOAL_KEYS`). A sub-goal position (``x, y``) is a disc
  joined to where the decision was made by the way it is to go (through ``via_x, via_y`` for a
  guide); a velocity (``vx, vy``) is an arrow from there, or from where the marble was decided at
  when the kind has no position (leave_corner); a board tilt (``bx, by``) is an arrow of the
  acceleration it gives the marble (its length that of :data:`TILT_ARROW_S2`).

Walls are drawn :data:`WALL_HEIGHT_M` high: a layout gives only their footprint.
"""

from __future__ import annotations

import math

from lfo_msgs_py import frames
from lfo_msgs_py.shapes import Point3, Rgba, Shape, arrow, box, cylinder, line_strip, sphere, text
from lfo_msgs_py.values import ActivePrimitive, ObjectState
from lfo_primitives_ros.maze.layout import Layout
from lfo_primitives_ros.maze.task import SUB_GOAL_KEYS, acceleration_of

__all__ = ['KIND_COLOURS', 'TILT_ARROW_S2', 'VELOCITY_ARROW_S', 'WALL_HEIGHT_M', 'MazeScene']

WALL_HEIGHT_M = 0.01
BOARD_THICKNESS_M = 0.004
VELOCITY_ARROW_S = 1.0
"""A velocity arrow is as long as the way covered at that velocity in this time (0.03 m/s: 3 cm)."""
TILT_ARROW_S2 = 0.1
"""A tilt arrow is the acceleration the tilt gives the marble times this (0.03 rad: 2 cm)."""
_FLAT_M = 0.0006
"""Discs and lines lie this thick (high) on the surface, so they show above the board."""
_SHORTEST_ARROW_M = 0.001
_LINE_M = 0.0015
_LABEL_M = 0.008
_GROUP = 'primitive'
"""The active primitive's shapes: one namespace, so a viewer switches the agent's intent on and off at once."""

_BOARD: Rgba = (0.93, 0.85, 0.68, 1.0)
_WALL: Rgba = (0.55, 0.35, 0.17, 1.0)
_HOLE: Rgba = (0.05, 0.05, 0.05, 1.0)
_GOAL: Rgba = (0.10, 0.70, 0.20, 1.0)
_PATH: Rgba = (0.20, 0.40, 0.90, 0.6)
_MARBLE: Rgba = (0.85, 0.10, 0.10, 1.0)
_VELOCITY: Rgba = (1.00, 0.55, 0.00, 1.0)
_TILT: Rgba = (0.35, 0.35, 0.35, 1.0)
_UNKNOWN: Rgba = (0.60, 0.60, 0.60, 1.0)
KIND_COLOURS: dict[str, Rgba] = {
    'leave_corner': (0.85, 0.20, 0.75, 0.8),
    'roll_to_corner': (0.50, 0.25, 0.85, 0.8),
    'roll_off_wall': (0.10, 0.75, 0.85, 0.8),
    'roll_from_wall': (0.90, 0.80, 0.10, 0.8),
    'guide': (0.95, 0.45, 0.10, 0.8),
}
"""One colour per primitive kind, so a person tells the kinds apart at a glance."""


class MazeScene:
    """The shapes of one layout; the task binding makes it from the node's ``layout`` parameter."""

    frame_id = frames.BOARD

    def __init__(self, layout: Layout) -> None:
        self.layout = layout

    def static_shapes(self) -> tuple[Shape, ...]:
        layout, lift = self.layout, _FLAT_M / 2
        return (
            box('board', (0.0, 0.0, -BOARD_THICKNESS_M / 2), (layout.width, layout.height, BOARD_THICKNESS_M), _BOARD),
            *(box('walls', ((w.x_min + w.x_max) / 2, (w.y_min + w.y_max) / 2, WALL_HEIGHT_M / 2),
                  (w.x_max - w.x_min, w.y_max - w.y_min, WALL_HEIGHT_M), _WALL) for w in layout.walls),
            *(cylinder('holes', (h.x, h.y, lift), 2 * h.radius, _FLAT_M, _HOLE) for h in layout.holes),
            cylinder('goal', (layout.goal.x, layout.goal.y, lift), 2 * layout.goal.radius, _FLAT_M, _GOAL),
            cylinder('start', (*layout.start, lift), 2 * layout.marble_radius, _FLAT_M, _PATH),
            line_strip('path', tuple((x, y, _FLAT_M) for x, y in layout.path.points), _LINE_M, _PATH),
        )

    def object_shapes(self, state: ObjectState) -> tuple[Shape, ...]:
        radius = self.layout.marble_radius
        centre = (state.x, state.y, radius)
        ball = sphere(state.object_name, centre, 2 * radius, _MARBLE)
        return (ball, *_arrow(state.object_name, centre, (state.vx, state.vy), VELOCITY_ARROW_S, _VELOCITY))

    def decision_shapes(self, decision: ActivePrimitive) -> tuple[Shape, ...]:
        """The active primitive's name and sub-goal; nothing for an idle decision (empty kind)."""
        kind, goal = decision.kind, decision.sub_goal
        if not kind:
            return ()
        origin: Point3 | None = None  # where the marble was when the decision was made
        if len(decision.state) >= 2 and math.isfinite(decision.state[0]) and math.isfinite(decision.state[1]):
            origin = (decision.state[0], decision.state[1], _FLAT_M)
        anchor: Point3 = origin or (0.0, 0.0, _FLAT_M)
        keys = SUB_GOAL_KEYS.get(kind)
        if keys is None:
            return (_label(anchor, f'{kind} #{decision.sequence}: not a maze primitive', _UNKNOWN),)
        if not all(k in goal and math.isfinite(goal[k]) for k in keys):
            return (_label(anchor, f'{kind} #{decision.sequence}: sub-goal incomplete', _UNKNOWN),)
        colour = KIND_COLOURS[kind]
        shapes: list[Shape] = []
        if 'x' in keys:
            anchor = (goal['x'], goal['y'], _FLAT_M)
            shapes.append(cylinder(_GROUP, anchor, 2 * self.layout.marble_radius + 0.004, _FLAT_M, colour))
            via = ((goal['via_x'], goal['via_y'], _FLAT_M),) \
                if all(math.isfinite(goal.get(k, math.nan)) for k in ('via_x', 'via_y')) else ()
            if origin is not None:
                shapes.append(line_strip(_GROUP, (origin, *via, anchor), _LINE_M, colour))
        if 'vx' in keys:
            shapes.extend(_arrow(_GROUP, anchor, (goal['vx'], goal['vy']), VELOCITY_ARROW_S, _VELOCITY))
        if 'bx' in keys:
            shapes.extend(_arrow(_GROUP, anchor, acceleration_of(goal['bx'], goal['by']), TILT_ARROW_S2, _TILT))
        return (*shapes, _label(anchor, f'{kind} #{decision.sequence}', colour))


def _arrow(group: str, tail: Point3, vector: tuple[float, float], scale: float, rgba: Rgba) -> tuple[Shape, ...]:
    """An arrow of ``vector * scale`` from ``tail``, or none where it would be too short to see."""
    dx, dy = vector[0] * scale, vector[1] * scale
    if not math.hypot(dx, dy) >= _SHORTEST_ARROW_M:
        return ()
    return (arrow(group, tail, (tail[0] + dx, tail[1] + dy, tail[2]), _LINE_M, rgba),)


def _label(at: Point3, words: str, rgba: Rgba) -> Shape:
    return text(_GROUP, (at[0], at[1], at[2] + 2 * WALL_HEIGHT_M), words, _LABEL_M, (*rgba[:3], 1.0))
