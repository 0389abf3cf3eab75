"""A maze layout: the board, its walls and holes, start, goal, and the reference path between them.

Layouts are YAML files (``config/maze/layouts/*.yaml``), all in metres in the ``board`` frame
(origin at the board's centre, x to the player's right, y away from the player)::

    schema: lfo_maze_layout
    version: 1
    name: serpentine
    board: {width: 0.276, height: 0.231}
    marble_radius: 0.0064
    walls: [[x_min, y_min, x_max, y_max], ...]      # axis-aligned blocks, outer frame included
    holes: [[x, y, radius], ...]
    markers: [[x, y], [x, y], [x, y], [x, y]]       # calibration markers, one per board corner
    start: [x, y]
    goal: [x, y, radius]
    path: [[x, y], ...]                              # from start to goal, through free space
    demonstration:                                   # optional: the scripted demonstrator's plan
      - {kind: leave_corner, to: [x, y], press: [ax, ay]}
    demonstrations:                                  # or several plans (not both): a person's variety
      - name: quick                                  # unique; the simulator's `demonstration` parameter picks one
        route: short, past the hole                  # which way it takes where the layout offers a choice
        style: {speed: 0.055}                        # the demonstrator's settings this game (DemonstratorParams)
        steps: [{kind: leave_corner, to: [x, y], press: [ax, ay]}, ...]

A person does not play every game alike, and where a layout offers a choice of way (short past a
hole, long along the walls) the demonstrations should take both, so that the learner has real
alternatives: hence several named plans, each with its own route and style. A file with the single
``demonstration`` list (version 1 as first written) reads as one plan named ``default``.

The reference path measures progress (how far along the maze the marble is) for the task
criterion and for detecting a marble stuck without progress. The simulator, the recogniser and
the learner all read the same file, so they agree on the geometry.

:func:`load_layout` rejects a malformed file with a message naming the entry and the problem.
"""

from __future__ import annotations

import bisect
import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

__all__ = [
    'DemonstrationPlan',
    'Hole',
    'Layout',
    'LayoutError',
    'Manoeuvre',
    'ReferencePath',
    'Wall',
    'load_layout',
]

SCHEMA = 'lfo_maze_layout'
VERSION = 1
_KEYS = {'schema', 'version', 'name', 'board', 'marble_radius', 'walls', 'holes', 'markers', 'start', 'goal',
         'path', 'demonstration', 'demonstrations'}
_OPTIONAL = {'demonstration', 'demonstrations'}
_PLAN_KEYS = {'name', 'route', 'style', 'steps'}


class LayoutError(ValueError):
    """A layout file that does not describe a playable maze."""


@dataclass(frozen=True, slots=True)
class Wall:
    """An axis-aligned block the marble cannot enter."""

    x_min: float
    y_min: float
    x_max: float
    y_max: float

    def distance(self, x: float, y: float) -> float:
        """Distance from a point to the block (0 inside it)."""
        dx = max(self.x_min - x, 0.0, x - self.x_max)
        dy = max(self.y_min - y, 0.0, y - self.y_max)
        return math.hypot(dx, dy)


@dataclass(frozen=True, slots=True)
class Hole:
    x: float
    y: float
    radius: float


@dataclass(frozen=True, slots=True)
class Manoeuvre:
    """One step of the demonstrator's plan: what it intends, where to, pressing towards which wall.

    ``press`` is an acceleration (m/s^2, board frame) the player keeps up to hold the marble
    against a wall while moving it; zero for free rolling.
    """

    kind: str
    to: tuple[float, float]
    press: tuple[float, float]


@dataclass(frozen=True, slots=True)
class DemonstrationPlan:
    """One way the scripted person plays the layout: its steps, the route they take and the player's style.

    ``style`` holds settings of the demonstrator (its ``DemonstratorParams`` field names, such as
    ``speed``) that differ in this game; the simulator checks the names, as this module does not know
    the demonstrator.
    """

    name: str
    route: str
    style: tuple[tuple[str, float], ...]
    steps: tuple[Manoeuvre, ...]


class ReferencePath:
    """A polyline from start to goal; progress is arc length (m) along it."""

    def __init__(self, points: Sequence[tuple[float, float]]) -> None:
        self.points = tuple(points)
        self._cumulative = [0.0]
        for (x0, y0), (x1, y1) in zip(self.points, self.points[1:], strict=False):
            self._cumulative.append(self._cumulative[-1] + math.hypot(x1 - x0, y1 - y0))
        # What progress() needs of each segment, worked out once: the referee asks every board period.
        self._segments = tuple(
            (x0, y0, x1 - x0, y1 - y0, s0, s1, s1 - s0, (s1 - s0) ** 2)
            for (x0, y0), (x1, y1), s0, s1 in zip(self.points, self.points[1:], self._cumulative,
                                                  self._cumulative[1:], strict=False)
        )

    @property
    def length(self) -> float:
        return self._cumulative[-1]

    def progress(self, x: float, y: float, *, near: float | None = None, window: float = 0.05) -> float:
        """Arc length of the closest path point to (x, y).

        With ``near``, only the stretch ``[near - window, near + window]`` is searched, so a marble
        next to a wall is not credited with the lane on the wall's other side.
        """
        lo, hi = (-math.inf, math.inf) if near is None else (near - window, near + window)
        # Arc length only grows along the path, so the segments reaching into [lo, hi] are one run.
        first = max(bisect.bisect_left(self._cumulative, lo) - 1, 0)
        end = bisect.bisect_right(self._cumulative, hi)
        best_distance, best_s = math.inf, 0.0
        for x0, y0, dx, dy, s0, s1, ds, ds2 in self._segments[first:end]:
            if s1 < lo or s0 > hi or s1 == s0:
                continue
            t = ((x - x0) * dx + (y - y0) * dy) / ds2
            t = min(max(t, (lo - s0) / ds, 0.0), (hi - s0) / ds, 1.0)
            px, py = x0 + t * dx, y0 + t * dy
            distance = math.hypot(x - px, y - py)
            if distance < best_distance:
                best_distance, best_s = distance, s0 + t * ds
        return best_s

    def point_at(self, s: float) -> tuple[float, float]:
        """The path point at arc length ``s`` (clamped to the path)."""
        s = min(max(s, 0.0), self.length)
        for i in range(len(self.points) - 1):
            s0, s1 = self._cumulative[i], self._cumulative[i + 1]
            if s <= s1 and s1 > s0:
                t = (s - s0) / (s1 - s0)
                (x0, y0), (x1, y1) = self.points[i], self.points[i + 1]
                return (x0 + t * (x1 - x0), y0 + t * (y1 - y0))
        return self.points[-1]


@dataclass(frozen=True, kw_only=True)
class Layout:
    name: str
    source: Path | None
    width: float
    height: float
    marble_radius: float
    walls: tuple[Wall, ...]
    holes: tuple[Hole, ...]
    markers: tuple[tuple[float, float], ...]
    start: tuple[float, float]
    goal: Hole
    path: ReferencePath
    demonstrations: tuple[DemonstrationPlan, ...]

    def plan(self, name: str) -> DemonstrationPlan:
        """The demonstration plan of that name (a KeyError naming the layout's plans if there is none)."""
        for plan in self.demonstrations:
            if plan.name == name:
                return plan
        known = ', '.join(p.name for p in self.demonstrations) or 'none'
        raise KeyError(f"layout '{self.name}' has no demonstration plan {name!r} (its plans: {known})")

    def clearance(self, x: float, y: float) -> float:
        """Distance from a point to the nearest wall."""
        return min(wall.distance(x, y) for wall in self.walls)

    def hole_at(self, x: float, y: float) -> Hole | None:
        """The hole whose opening contains the point, if any."""
        for hole in self.holes:
            if (x - hole.x) ** 2 + (y - hole.y) ** 2 < hole.radius**2:
                return hole
        return None

    def free(self, x: float, y: float) -> bool:
        """Whether a marble centred at (x, y) touches no wall and is over no hole."""
        return self.clearance(x, y) >= self.marble_radius - 1e-9 and self.hole_at(x, y) is None

    def on_board(self, x: float, y: float) -> bool:
        return abs(x) <= self.width / 2 and abs(y) <= self.height / 2


def _numbers(value: Any, count: int, where: str) -> tuple[float, ...]:
    if not isinstance(value, list) or len(value) != count:
        raise LayoutError(f'{where}: expected a list of {count} numbers, got {value!r}')
    numbers = []
    for item in value:
        if isinstance(item, bool) or not isinstance(item, (int, float)) or not math.isfinite(item):
            raise LayoutError(f'{where}: {item!r} is not a finite number')
        numbers.append(float(item))
    return tuple(numbers)


def _list(document: dict[str, Any], key: str, where: str) -> list[Any]:
    value = document[key]
    if not isinstance(value, list) or not value:
        raise LayoutError(f'{where}: {key} must be a non-empty list')
    return value


def _parse(document: Any, where: str, source: Path | None) -> Layout:
    if not isinstance(document, dict):
        raise LayoutError(f'{where}: expected a mapping at the top level')
    unknown = sorted(set(document) - _KEYS)
    if unknown:
        raise LayoutError(f'{where}: unknown key(s) {", ".join(unknown)}')
    missing = sorted(_KEYS - _OPTIONAL - set(document))
    if missing:
        raise LayoutError(f'{where}: missing key(s) {", ".join(missing)}')
    if document['schema'] != SCHEMA or document['version'] != VERSION:
        raise LayoutError(
            f"{where}: schema {document['schema']!r} version {document['version']!r} is not "
            f'{SCHEMA!r} version {VERSION}'
        )
    board = document['board']
    if not isinstance(board, dict) or set(board) != {'width', 'height'}:
        raise LayoutError(f'{where}: board must be {{width: m, height: m}}')
    width, height = _numbers([board['width'], board['height']], 2, f'{where}: board')
    if not (0.05 <= width <= 2.0 and 0.05 <= height <= 2.0):
        raise LayoutError(f'{where}: board {width} x {height} m is not a plausible board size')
    (radius,) = _numbers([document['marble_radius']], 1, f'{where}: marble_radius')
    if not 0.001 <= radius <= 0.05:
        raise LayoutError(f'{where}: marble_radius {radius} m is implausible')

    walls = []
    for i, entry in enumerate(_list(document, 'walls', where)):
        x0, y0, x1, y1 = _numbers(entry, 4, f'{where}: walls[{i}]')
        if not (x0 < x1 and y0 < y1):
            raise LayoutError(f'{where}: walls[{i}] needs x_min < x_max and y_min < y_max')
        if max(abs(x0), abs(x1)) > width / 2 + 1e-9 or max(abs(y0), abs(y1)) > height / 2 + 1e-9:
            raise LayoutError(f'{where}: walls[{i}] lies outside the board')
        walls.append(Wall(x0, y0, x1, y1))

    holes = []
    for i, entry in enumerate(_list(document, 'holes', where)):
        x, y, r = _numbers(entry, 3, f'{where}: holes[{i}]')
        if r <= radius * 0.5:
            raise LayoutError(f'{where}: holes[{i}] radius {r} m is too small to capture the marble')
        holes.append(Hole(x, y, r))

    markers = tuple(_numbers(m, 2, f'{where}: markers[{i}]') for i, m in enumerate(_list(document, 'markers', where)))
    if len(markers) != 4:
        raise LayoutError(f'{where}: markers must list 4 points, one per board corner')
    start = _numbers(document['start'], 2, f'{where}: start')
    gx, gy, gr = _numbers(document['goal'], 3, f'{where}: goal')
    path = tuple(_numbers(p, 2, f'{where}: path[{i}]') for i, p in enumerate(_list(document, 'path', where)))
    if len(path) < 2:
        raise LayoutError(f'{where}: path needs at least 2 points')

    if 'demonstration' in document and 'demonstrations' in document:
        raise LayoutError(f'{where}: give demonstration (one plan) or demonstrations (several), not both')
    if document.get('demonstration'):
        plans = [DemonstrationPlan(name='default', route='', style=(),
                                   steps=_steps(document['demonstration'], f'{where}: demonstration'))]
    else:
        plans = _plans(document.get('demonstrations') or [], where)
    if len({plan.name for plan in plans}) != len(plans):
        raise LayoutError(f'{where}: demonstrations: plan names must be unique')

    layout = Layout(
        name=str(document['name']), source=source, width=width, height=height, marble_radius=radius,
        walls=tuple(walls), holes=tuple(holes), markers=markers, start=start, goal=Hole(gx, gy, gr),
        path=ReferencePath(path), demonstrations=tuple(plans),
    )
    _check_playable(layout, where)
    return layout


def _steps(entries: Any, where: str) -> tuple[Manoeuvre, ...]:
    if not isinstance(entries, list) or not entries:
        raise LayoutError(f'{where}: expected a non-empty list of {{kind, to, press}}')
    steps = []
    for i, step in enumerate(entries):
        at = f'{where}[{i}]'
        if not isinstance(step, dict) or not {'kind', 'to'} <= set(step) <= {'kind', 'to', 'press'}:
            raise LayoutError(f'{at}: expected {{kind, to, press}}')
        if not isinstance(step['kind'], str) or not step['kind']:
            raise LayoutError(f'{at}: kind must be a primitive name')
        steps.append(Manoeuvre(kind=step['kind'], to=_numbers(step['to'], 2, f'{at}.to'),
                               press=_numbers(step.get('press', [0.0, 0.0]), 2, f'{at}.press')))
    return tuple(steps)


def _plans(entries: Any, where: str) -> list[DemonstrationPlan]:
    if not isinstance(entries, list):
        raise LayoutError(f'{where}: demonstrations must be a list of plans')
    plans = []
    for i, entry in enumerate(entries):
        at = f'{where}: demonstrations[{i}]'
        if not isinstance(entry, dict) or not {'name', 'steps'} <= set(entry) <= _PLAN_KEYS:
            raise LayoutError(f'{at}: expected {{name, route, style, steps}}')
        if not isinstance(entry['name'], str) or not entry['name']:
            raise LayoutError(f'{at}: name must be a non-empty string')
        style = entry.get('style') or {}
        if not isinstance(style, dict) or not all(isinstance(k, str) for k in style):
            raise LayoutError(f'{at}: style must map setting names to numbers')
        values = _numbers(list(style.values()), len(style), f'{at}.style')
        plans.append(DemonstrationPlan(name=entry['name'], route=str(entry.get('route', '')),
                                       style=tuple(zip(style, values, strict=True)),
                                       steps=_steps(entry['steps'], f'{at}.steps')))
    return plans


def _check_playable(layout: Layout, where: str) -> None:
    for i, hole in enumerate(layout.holes):
        if not layout.on_board(hole.x, hole.y) or layout.clearance(hole.x, hole.y) < hole.radius:
            raise LayoutError(f'{where}: holes[{i}] at ({hole.x}, {hole.y}) overlaps a wall or the board edge')
    for i, (x, y) in enumerate(layout.markers):
        if not layout.on_board(x, y):
            raise LayoutError(f'{where}: markers[{i}] lies outside the board')
    if not layout.free(*layout.start):
        raise LayoutError(f'{where}: the start {layout.start} is inside a wall or over a hole')
    goal = layout.goal
    if not layout.on_board(goal.x, goal.y) or layout.clearance(goal.x, goal.y) < layout.marble_radius:
        raise LayoutError(f'{where}: the goal lies in a wall or off the board')
    for i, (x, y) in enumerate(layout.path.points):
        if layout.clearance(x, y) < layout.marble_radius - 1e-9:
            raise LayoutError(f'{where}: path[{i}] ({x}, {y}) is closer to a wall than the marble radius')
    if math.dist(layout.path.points[0], layout.start) > 2 * layout.marble_radius:
        raise LayoutError(f'{where}: the path must begin at the start')
    if math.dist(layout.path.points[-1], (goal.x, goal.y)) > goal.radius:
        raise LayoutError(f'{where}: the path must end inside the goal')


def load_layout(path: str | Path) -> Layout:
    """Load and check a layout file."""
    path = Path(path)
    try:
        document = yaml.safe_load(path.read_text())
    except OSError as error:
        raise LayoutError(f'cannot read layout {path}: {error.strerror}') from None
    except yaml.YAMLError as error:
        raise LayoutError(f'{path}: not valid YAML ({error})') from None
    return _parse(document, str(path), path.resolve())
