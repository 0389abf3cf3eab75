"""Action generation for the maze: one controller per primitive, from (observation, sub-goal) to a board tilt.

Every controller steers the marble's velocity towards a goal the sub-goal gives, with the board's
tilt as the actuator (a rolling ball accelerates at (5/7) g sin(tilt)); what differs is the goal
and what the primitive presses against:

- *leave_corner* holds the tilt the teacher held as the marble left the corner and adds velocity
  feedback towards the teacher's exit velocity;
- *roll_to_corner* rolls along the wall into the sub-goal's corner, slowing as it nears;
- *roll_off_wall* rolls along the wall to its end at the sub-goal's exit velocity, then takes the
  sub-goal's final tilt;
- *roll_from_wall* rolls on the wall towards the point where the teacher left it;
- *guide* rolls free through the sub-goal's via point (where the person's way bent) towards its end point at its speed, and on
  at the end velocity once there (the last free roll of a game goes into the goal).

Every kind steers the marble clear of a hole its roll is heading over (none aims into one, but each steered by
its own goal alone). Wall kinds keep a gentle push towards the wall the marble is on, as people do, and towards the nearest wall
along the way when it is off every wall: with the push only in contact, a marble knocked off the lower inner
wall rolled on free and fell into the middle lane's holes 30-40 mm above it (6 of the 11 falls in 120 games of the
observation-only agent on the six board variants; none with the push). A controller
decides completion with the same observable events recognition cuts primitives by
(:class:`~lfo_primitives_ros.maze.task.ContactEvents`), so "done" means what it meant when the
person was watched; an event that ends the primitive the wrong way (a roll off a wall that left
the wall along its length) is a failure. Commands never exceed ``max_tilt``.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

from lfo_msgs_py.values import OutcomeResult, TiltCommand
from lfo_primitives_ros.maze.layout import Layout
from lfo_primitives_ros.maze.task import (
    KINDS,
    SUB_GOAL_KEYS,
    ContactEvents,
    ContactParams,
    EventKind,
    MazeGeometry,
    Observation,
    acceleration_of,
    tilt_for,
)

__all__ = ['ControllerParams', 'PrimitiveController', 'controller_maker', 'controller_params']

_COMPLETES = {
    'leave_corner': {EventKind.CLEARED},
    'roll_to_corner': {EventKind.CAPTURED},
    'roll_off_wall': {EventKind.ROLLED_OFF},
    'roll_from_wall': {EventKind.RELEASED},
    'guide': {EventKind.TOUCHED},
}
_FAILS = {
    'leave_corner': set(),
    'roll_to_corner': {EventKind.RELEASED, EventKind.ROLLED_OFF},
    'roll_off_wall': {EventKind.RELEASED, EventKind.CAPTURED},
    'roll_from_wall': {EventKind.ROLLED_OFF, EventKind.CAPTURED},
    'guide': {EventKind.CAPTURED},
}
_PRESSES = {'roll_to_corner', 'roll_off_wall', 'roll_from_wall'}
_BACK_TO_WALL_M = 0.03
"""A wall kind presses a marble this far off every wall (its surface to the wall's) back to the nearest wall along
its way: less than half of a lane (7 cm), so never towards the wall across it."""


@dataclass(frozen=True, kw_only=True)
class ControllerParams:
    max_tilt: float = 0.03
    """The largest tilt (rad) a controller asks for; the driver's own limit is larger."""
    velocity_gain: float = 3.0
    """Acceleration asked per m/s of velocity error (1/s)."""
    min_speed: float = 0.02
    max_speed: float = 0.06
    """The speed (m/s) taken from a sub-goal is kept within these."""
    slow_radius: float = 0.03
    corner_approach_speed: float = 0.015
    min_push: float = 0.08
    """A marble slower than wanted gets at least this acceleration (m/s^2) along the way (stiction)."""
    press: float = 0.08
    """Acceleration (m/s^2) pressing the marble onto the wall it rolls on."""
    arrive_m: float = 0.006
    """A guide within this of a point (its via point, its end) has reached it."""
    release_lead_m: float = 0.015
    """A roll from a wall stops pressing this far before the point where it is to leave the wall."""
    hole_margin_m: float = 0.015
    """A marble whose roll would bring its centre within a hole's radius and this much of the hole's centre...

    As far as a marble needs to turn away: at ``max_speed`` under ``max_tilt`` (0.21 m/s^2) it takes 8.6 mm to
    stop closing in, and the board about 0.1 s (6 mm) more to reach that tilt. Steered from 6 mm, marbles
    crossing the narrow layout's 5 cm lanes came too near a hole to turn."""
    hole_horizon_s: float = 0.4
    """...within this time, rolling on as it rolls now, is steered clear of it."""
    hole_push: float = 0.2
    """Acceleration (m/s^2) steering clear of a hole, at a roll straight over its centre (less the nearer it misses)."""


def controller_params(values: Mapping[str, Any]) -> ControllerParams:
    """The controllers' parameters (``max_tilt``, ``velocity_gain``, ``press``; a node's or a file's) as ControllerParams."""
    return ControllerParams(**{name: values[name] for name in ('max_tilt', 'velocity_gain', 'press') if name in values})


def controller_maker(layout: Layout) -> Callable[[str, Mapping[str, Any]], PrimitiveController]:
    """The maze's controllers on ``layout``, one kind at a time from the controllers' parameter values.

    The task binding (nodes) and the in-process agent (:func:`~lfo_primitives_ros.framework.agent.agent_from_parameters`)
    both make their controllers with it, from the same values.
    """
    return lambda kind, values: PrimitiveController(kind, layout, controller_params(values), ContactParams())


class PrimitiveController:
    """The policy of one primitive kind; :meth:`begin` it with a sub-goal, then :meth:`step` every observation."""

    def __init__(self, kind: str, layout: Layout, params: ControllerParams, contact: ContactParams) -> None:
        if kind not in KINDS:
            raise ValueError(f'{kind!r} is not a maze primitive; the maze has {", ".join(KINDS)}')
        self.kind = kind
        self.params = params
        self._layout = layout.name
        self._geometry = MazeGeometry(layout, contact)
        self._events = ContactEvents(self._geometry)
        self._holes = layout.holes
        self._goal: dict[str, float] = {}
        self._wall_normal: tuple[float, float] | None = None
        self._via = False

    def begin(self, obs: Observation, sub_goal: dict[str, float]) -> None:
        """Start towards ``sub_goal``; raises ValueError for one that lacks this kind's keys or is not finite."""
        needed = set(SUB_GOAL_KEYS[self.kind]) | ({'via_x', 'via_y'} if {'via_x', 'via_y'} & set(sub_goal) else set())
        missing = sorted(needed - set(sub_goal))
        if missing:
            raise ValueError(f'a {self.kind} sub-goal needs {", ".join(missing)}')
        if not all(math.isfinite(sub_goal[key]) for key in needed):
            raise ValueError(f'{self.kind} sub-goal {sub_goal} is not finite')
        self._goal = dict(sub_goal)
        self._events.reset()
        self._events.update(obs)
        if self.kind == 'leave_corner':
            self._events.captured_at = (obs.x, obs.y)  # leaving is measured from where it is now
        self._wall_normal = None
        self._via = 'via_x' in self._goal

    def describe(self) -> dict[str, str]:
        return {'layout': self._layout}

    def step(self, obs: Observation) -> tuple[TiltCommand, OutcomeResult | None, str]:
        """The tilt to hold now, and the primitive's result once it has ended (with why)."""
        result, detail = None, ''
        for event in self._events.update(obs):  # completion wins over a failure seen in the same frame
            if event.kind in _COMPLETES[self.kind]:
                result, detail = OutcomeResult.COMPLETED, event.kind.value
                break
            if event.kind in _FAILS[self.kind]:
                result, detail = OutcomeResult.FAILED, f'{event.kind.value} instead'
        ax, ay = self._acceleration(obs)
        clear_x, clear_y = self._clear_of_holes(obs)
        ax, ay = ax + clear_x, ay + clear_y
        if not (math.isfinite(ax) and math.isfinite(ay)):  # never turn a bad number into a tilt
            return TiltCommand(x=0.0, y=0.0), OutcomeResult.FAILED, f'no finite command from {obs}'
        return self._tilt(ax, ay), result, detail

    def _acceleration(self, obs: Observation) -> tuple[float, float]:
        p, goal = self.params, self._goal
        if self.kind == 'leave_corner':
            ax, ay = acceleration_of(goal['bx'], goal['by'])
            return (ax + p.velocity_gain * (goal['vx'] - obs.vx), ay + p.velocity_gain * (goal['vy'] - obs.vy))
        dx, dy = goal['x'] - obs.x, goal['y'] - obs.y
        if self.kind == 'guide' and self._via:
            vx, vy = goal['via_x'] - obs.x, goal['via_y'] - obs.y
            # Through the halfway point first: until it is passed, or as near as the end.
            if vx * (goal['x'] - goal['via_x']) + vy * (goal['y'] - goal['via_y']) > 0 and \
                    math.hypot(vx, vy) > p.arrive_m:
                dx, dy = vx, vy
            else:
                self._via = False
        distance = math.hypot(dx, dy)
        if self.kind == 'roll_off_wall' and self._past(dx, dy):
            return acceleration_of(goal['bx'], goal['by'])  # at the end: the tilt that rolls it off
        if self.kind == 'guide' and not self._via and (distance < p.arrive_m or self._past(dx, dy)):
            # Arrived: roll on as the teacher was rolling there (into the goal, or until a wall is met).
            return (p.velocity_gain * (goal['vx'] - obs.vx), p.velocity_gain * (goal['vy'] - obs.vy))
        speed = min(max(math.hypot(goal.get('vx', 0.0), goal.get('vy', 0.0)), p.min_speed), p.max_speed)
        if self.kind == 'roll_to_corner':
            speed = max(p.corner_approach_speed, p.max_speed * min(1.0, distance / p.slow_radius))
        ux, uy = (dx / distance, dy / distance) if distance > 1e-6 else (0.0, 0.0)
        ax = p.velocity_gain * (speed * ux - obs.vx)
        ay = p.velocity_gain * (speed * uy - obs.vy)
        along = ax * ux + ay * uy
        if math.hypot(obs.vx, obs.vy) < speed and along < p.min_push:
            ax += (p.min_push - along) * ux
            ay += (p.min_push - along) * uy
        if self.kind in _PRESSES and not (self.kind == 'roll_from_wall' and distance < p.release_lead_m):
            nx, ny = self._pressing(obs, ux, uy)
            ax -= p.press * nx
            ay -= p.press * ny
        return ax, ay

    def _clear_of_holes(self, obs: Observation) -> tuple[float, float]:
        """The acceleration that steers the marble's roll clear of the holes it is heading over, if any.

        The roll is taken straight on at the marble's velocity for ``hole_horizon_s``; where it comes
        within a hole's radius and ``hole_margin_m`` of the hole's centre, the marble is pushed from the
        centre towards that closest point (across its way), harder the nearer the centre. None of the
        primitives aims into a hole, but each steers by its own goal alone: a marble released from a
        wall in a 5 cm lane, or knocked off its line by the board, rolled over a hole in the lane's
        middle with nothing to turn it. A marble at rest or rolling away from a hole is left alone: pushed
        off a hole it was not nearing, slow marbles on a sticky board were held against their goal and stalled.
        """
        p = self.params
        speed2 = obs.vx * obs.vx + obs.vy * obs.vy
        if speed2 < 1e-12:  # at rest: heading over no hole
            return 0.0, 0.0
        reach = math.sqrt(speed2) * p.hole_horizon_s + p.hole_margin_m
        ax = ay = 0.0
        for hole in self._holes:
            rx, ry = hole.x - obs.x, hole.y - obs.y
            clear = hole.radius + p.hole_margin_m
            if abs(rx) > reach + clear or abs(ry) > reach + clear:
                continue
            closing = rx * obs.vx + ry * obs.vy
            if closing <= 0.0:  # rolling away from it
                continue
            t = min(closing / speed2, p.hole_horizon_s)
            cx, cy = obs.x + obs.vx * t - hole.x, obs.y + obs.vy * t - hole.y
            miss = math.hypot(cx, cy)
            if miss >= clear:
                continue
            if miss < 1e-6:  # straight over the centre: either side, the one to the left of the way
                cx, cy, miss = -obs.vy, obs.vx, math.sqrt(speed2)
            push = p.hole_push * (clear - miss) / clear
            ax += push * cx / miss
            ay += push * cy / miss
        return ax, ay

    def _past(self, dx: float, dy: float) -> bool:
        """Whether the marble is beyond the sub-goal's point, going the way the sub-goal's velocity goes."""
        return dx * self._goal['vx'] + dy * self._goal['vy'] <= 0.0

    def _pressing(self, obs: Observation, ux: float, uy: float) -> tuple[float, float]:
        """The normal of the wall the marble rolls along (across the way it goes), or none."""
        contacts = self._geometry.contacts(obs.x, obs.y, within=self._geometry.params.release_m)
        along = [c for c in contacts if abs(c.nx * ux + c.ny * uy) < 0.5]
        if along:
            self._wall_normal = (along[0].nx, along[0].ny)
        elif not contacts:
            # Off every wall (knocked off it, or chosen out in a lane): press towards the nearest wall along the
            # way, so the marble goes back to it rather than wander on into the lane's holes.
            near = [c for c in self._geometry.contacts(obs.x, obs.y, within=_BACK_TO_WALL_M)
                    if abs(c.nx * ux + c.ny * uy) < 0.5]
            self._wall_normal = (near[0].nx, near[0].ny) if near else None
        return self._wall_normal or (0.0, 0.0)

    def _tilt(self, ax: float, ay: float) -> TiltCommand:
        tilt_x, tilt_y = tilt_for(ax, ay, max_tilt=self.params.max_tilt)
        return TiltCommand(x=tilt_x, y=tilt_y)
