"""The air hockey table as a person watching it sees it: the table, puck, paddles and what the agent intends, as shapes.

``scene_markers`` publishes these (through :func:`lfo_msgs_py.codecs.shapes_to_marker_array`) for
RViz or Foxglove, in the ``table`` frame, metres, z up from the playing surface:

- the table, once: its surface with the centre line, the four rims (the end rims with their goal
  openings) and each goal's mouth, the robot's in blue, the person's in red;
- the puck and the two paddles where vision last saw them, each with an arrow of its velocity
  (its length the way covered in :data:`VELOCITY_ARROW_S`);
- the active primitive: its name, and its sub-goal drawn from that kind's keys
  (:data:`~lfo_primitives_ros.hockey.task.SUB_GOAL_KEYS`), on the robot's side as every decision is.
  A shot's target is a disc on the person's goal line at ``target_y``, joined to where the puck was
  when the decision was made, through the rim point (``rim_x, rim_y``) for a bank shot, with its
  speed in the label; defend_goal's and idle's paddle position (``x, y``) is a disc joined to the
  puck (the one it blocks) or alone; slow_puck's wanted puck velocity (``vx, vy``) is an arrow from
  the puck.
"""

from __future__ import annotations

import math

from lfo_msgs_py import frames
from lfo_msgs_py.shapes import Point3, Rgba, Shape, arrow, box, cylinder, line_strip, text
from lfo_msgs_py.values import ActivePrimitive, ObjectState
from lfo_primitives_ros.hockey.table import Table
from lfo_primitives_ros.hockey.task import SUB_GOAL_KEYS

__all__ = ['KIND_COLOURS', 'VELOCITY_ARROW_S', 'HockeyScene']

VELOCITY_ARROW_S = 0.2
"""A velocity arrow is as long as the way covered at that velocity in this time (3 m/s: 60 cm)."""
SURFACE_THICKNESS_M = 0.02
GOAL_DEPTH_M = 0.06
"""How far behind its line a goal's mouth is drawn."""
_FLAT_M = 0.002
_SHORTEST_ARROW_M = 0.005
_LINE_M = 0.006
_LABEL_M = 0.04
_GROUP = 'primitive'
"""The active primitive's shapes: one namespace, so a viewer switches the agent's intent on and off at once."""

_SURFACE: Rgba = (0.92, 0.94, 0.96, 1.0)
_RIM: Rgba = (0.25, 0.25, 0.30, 1.0)
_LINE: Rgba = (0.80, 0.20, 0.20, 0.6)
_ROBOT: Rgba = (0.15, 0.35, 0.85, 1.0)
_PERSON: Rgba = (0.85, 0.20, 0.15, 1.0)
_PUCK: Rgba = (0.05, 0.05, 0.05, 1.0)
_VELOCITY: Rgba = (1.00, 0.55, 0.00, 1.0)
_UNKNOWN: Rgba = (0.60, 0.60, 0.60, 1.0)
_OBJECTS: dict[str, Rgba] = {'puck': _PUCK, 'robot_paddle': _ROBOT, 'person_paddle': _PERSON}
KIND_COLOURS: dict[str, Rgba] = {
    'straight_shot': (0.95, 0.45, 0.10, 0.8),
    'bank_shot': (0.85, 0.20, 0.75, 0.8),
    'defend_goal': (0.10, 0.75, 0.85, 0.8),
    'slow_puck': (0.90, 0.80, 0.10, 0.8),
    'idle': (0.50, 0.50, 0.50, 0.8),
}
"""One colour per primitive kind, so a person tells the kinds apart at a glance."""


class HockeyScene:
    """The shapes of one table; the task binding makes it from the node's ``table`` parameter."""

    frame_id = frames.TABLE

    def __init__(self, table: Table) -> None:
        self.table = table

    def static_shapes(self) -> tuple[Shape, ...]:
        t = self.table
        half_l, half_w, rim, height = t.length / 2, t.width / 2, t.rim_thickness, t.rim_height
        side_x = t.length + 2 * rim
        end_y = (t.width - t.goal_width) / 2  # each end rim's two pieces, either side of the opening
        ends = tuple(box('rims', (sx * (half_l + rim / 2), sy * (t.goal_width / 2 + end_y / 2), height / 2),
                         (rim, end_y, height), _RIM) for sx in (-1, 1) for sy in (-1, 1))
        return (
            box('surface', (0.0, 0.0, -SURFACE_THICKNESS_M / 2), (t.length, t.width, SURFACE_THICKNESS_M), _SURFACE),
            line_strip('centre_line', ((0.0, -half_w, _FLAT_M), (0.0, half_w, _FLAT_M)), _LINE_M, _LINE),
            *(box('rims', (0.0, sy * (half_w + rim / 2), height / 2), (side_x, rim, height), _RIM) for sy in (-1, 1)),
            *ends,
            *(box('goals', (sx * (half_l + GOAL_DEPTH_M / 2), 0.0, _FLAT_M / 2), (GOAL_DEPTH_M, t.goal_width, _FLAT_M),
                  colour) for sx, colour in ((-1, _ROBOT), (1, _PERSON))),
        )

    def object_shapes(self, state: ObjectState) -> tuple[Shape, ...]:
        t = self.table
        is_puck = state.object_name == 'puck'
        radius, height = (t.puck_radius, t.puck_height) if is_puck else (t.mallet_radius, t.mallet_height)
        centre = (state.x, state.y, height / 2)
        body = cylinder(state.object_name, centre, 2 * radius, height, _OBJECTS.get(state.object_name, _UNKNOWN))
        return (body, *_arrow(state.object_name, (state.x, state.y, height), (state.vx, state.vy), _VELOCITY))

    def decision_shapes(self, decision: ActivePrimitive) -> tuple[Shape, ...]:
        """The active primitive's name and sub-goal; nothing for an idle decision (empty kind)."""
        kind, goal = decision.kind, decision.sub_goal
        if not kind:
            return ()
        puck: Point3 | None = None  # where the puck was when the decision was made
        if len(decision.state) >= 2 and math.isfinite(decision.state[0]) and math.isfinite(decision.state[1]):
            puck = (decision.state[0], decision.state[1], _FLAT_M)
        anchor: Point3 = puck or (0.0, 0.0, _FLAT_M)
        keys = SUB_GOAL_KEYS.get(kind)
        if keys is None:
            return (_label(anchor, f'{kind} #{decision.sequence}: not a hockey primitive', _UNKNOWN),)
        if not all(k in goal and math.isfinite(goal[k]) for k in keys):
            return (_label(anchor, f'{kind} #{decision.sequence}: sub-goal incomplete', _UNKNOWN),)
        colour = KIND_COLOURS[kind]
        words = f'{kind} #{decision.sequence}'
        shapes: list[Shape] = []
        if 'target_y' in keys:  # a shot: the target on the person's goal line, the way there
            anchor = (self.table.length / 2, goal['target_y'], _FLAT_M)
            via = ((goal['rim_x'], goal['rim_y'], _FLAT_M),) if 'rim_x' in keys else ()
            words += f" {goal['speed']:.1f} m/s"
        elif 'x' in keys:  # where the paddle is to be: the block, the rest
            anchor, via = (goal['x'], goal['y'], _FLAT_M), ()
        if 'target_y' in keys or 'x' in keys:
            shapes.append(cylinder(_GROUP, anchor, 2 * self.table.mallet_radius, _FLAT_M, colour))
            if puck is not None:
                shapes.append(line_strip(_GROUP, (puck, *via, anchor), _LINE_M, colour))
        if 'vx' in keys:
            shapes.extend(_arrow(_GROUP, anchor, (goal['vx'], goal['vy']), colour))
        return (*shapes, _label(anchor, words, colour))


def _arrow(group: str, tail: Point3, vector: tuple[float, float], rgba: Rgba) -> tuple[Shape, ...]:
    """An arrow of ``vector`` times :data:`VELOCITY_ARROW_S` from ``tail``, or none where it would be too short to see."""
    dx, dy = vector[0] * VELOCITY_ARROW_S, vector[1] * VELOCITY_ARROW_S
    if not math.hypot(dx, dy) >= _SHORTEST_ARROW_M:
        return ()
    return (arrow(group, tail, (tail[0] + dx, tail[1] + dy, tail[2]), _LINE_M, rgba),)


def _label(at: Point3, words: str, rgba: Rgba) -> Shape:
    return text(_GROUP, (at[0], at[1], at[2] + 0.08), words, _LABEL_M, (*rgba[:3], 1.0))
