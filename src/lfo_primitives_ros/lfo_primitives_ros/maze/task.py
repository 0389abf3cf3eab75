"""The maze task as the framework sees it: its primitives, its selection state, and what is observable.

Everything the generic framework (database, selection, controller gating) must not know about
marbles lives here: the five primitive kinds of the paper, the state ``(Mx, My, dMx, dMy, Bx, By)``
a decision is made in, each kind's sub-goal keys, and the contact geometry both recognition and the
controllers decide with. Recognition and execution use the same events, so that "the primitive
ended" means the same thing when a person was observed and when the agent plays: a marble
*captured* in a corner, *clear* of the corner it was captured in, *touching* a wall, *released*
from it, and whether it left past the wall's end.
"""

from __future__ import annotations

import bisect
import enum
import itertools
import math
from collections import deque
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from lfo_msgs_py.values import BoardTilt, ObjectState
from lfo_primitives_ros.maze.layout import Layout, Wall

__all__ = [
    'KINDS',
    'STATE_NAMES',
    'SUB_GOAL_KEYS',
    'BoardSight',
    'Contact',
    'ContactEvents',
    'ContactParams',
    'Event',
    'EventKind',
    'MazeGeometry',
    'Observation',
    'ObservationAssembler',
    'acceleration_of',
    'tilt_for',
]

ROLLING_G = 5.0 / 7.0 * 9.81
"""A solid ball rolling on a board tilted by theta accelerates at (5/7) g sin(theta)."""


def tilt_for(ax: float, ay: float, *, max_tilt: float) -> tuple[float, float]:
    """The board tilt ``(tilt_x, tilt_y)`` that rolls the marble at (ax, ay) m/s^2, within ``max_tilt``.

    a_x = (5/7) g sin(tilt_y), a_y = -(5/7) g sin(tilt_x): see :mod:`lfo_msgs_py.frames`.
    """
    if not (math.isfinite(ax) and math.isfinite(ay)):
        raise ValueError(f'acceleration ({ax}, {ay}) is not finite')
    limit = math.sin(max_tilt) * ROLLING_G
    return (-math.asin(max(-limit, min(limit, ay)) / ROLLING_G), math.asin(max(-limit, min(limit, ax)) / ROLLING_G))


def acceleration_of(tilt_x: float, tilt_y: float) -> tuple[float, float]:
    """The marble's acceleration (m/s^2) on a board at this tilt (no rolling resistance)."""
    return (ROLLING_G * math.sin(tilt_y), -ROLLING_G * math.sin(tilt_x))


KINDS = ('leave_corner', 'roll_to_corner', 'roll_off_wall', 'roll_from_wall', 'guide')
STATE_NAMES = ('Mx', 'My', 'dMx', 'dMy', 'Bx', 'By')

SUB_GOAL_KEYS: dict[str, tuple[str, ...]] = {
    # The board's tilt once the marble is moving out, and the marble's velocity leaving.
    'leave_corner': ('bx', 'by', 'vx', 'vy'),
    # The corner the marble ends in, and the tilt holding it there.
    'roll_to_corner': ('x', 'y', 'bx', 'by'),
    # Where and how fast the marble rolls off the wall's end, and the tilt at that moment (paper, sec. 2).
    'roll_off_wall': ('x', 'y', 'vx', 'vy', 'bx', 'by'),
    # Where and how fast the marble leaves the wall.
    'roll_from_wall': ('x', 'y', 'vx', 'vy', 'bx', 'by'),
    # Where the free roll ends and the velocity there; the recogniser adds where its way bent (via_x, via_y).
    'guide': ('x', 'y', 'vx', 'vy'),
}
"""Each kind's sub-goal: the outcome its instance reached, in the end-of-primitive state's terms."""


@dataclass(frozen=True, slots=True)
class Observation:
    """One camera frame of the task: marble position (m) and velocity (m/s), board tilt (rad)."""

    stamp_ns: int
    x: float
    y: float
    vx: float
    vy: float
    bx: float
    by: float

    @property
    def state(self) -> tuple[float, float, float, float, float, float]:
        """The selection state ``(Mx, My, dMx, dMy, Bx, By)``."""
        return (self.x, self.y, self.vx, self.vy, self.bx, self.by)

    @property
    def speed(self) -> float:
        return math.hypot(self.vx, self.vy)

    def sub_goal(self, kind: str) -> dict[str, float]:
        """This frame as the outcome of a primitive of ``kind`` that ended here."""
        return {key: getattr(self, key) for key in SUB_GOAL_KEYS[kind]}


@dataclass(frozen=True, kw_only=True)
class ContactParams:
    touch_m: float = 0.0015
    """A marble whose surface is nearer a wall than this touches it (vision noise is ~0.4 mm)."""
    release_m: float = 0.006
    """...and is released once it is farther than this: wooden walls bounce a marble that hits them a few
    millimetres back, which is still rolling on the wall."""
    corner_m: float = 0.006
    """A marble touching one wall and this near a wall across is in the corner (people stop a little short of it)."""
    capture_speed: float = 0.012
    """A marble in a corner moving on average slower than this (m/s) ..."""
    capture_dwell_s: float = 0.15
    """... for this long is captured."""
    clear_m: float = 0.008
    """A captured marble this far from where it was captured has left the corner."""
    end_margin_m: float = 0.001
    """A marble released beyond a wall's end (by this much) rolled off the end rather than away."""
    touch_dwell_s: float = 0.15
    """A touch shorter than this is a brush in passing, not rolling on the wall."""
    release_dwell_s: float = 0.3
    """A release shorter than this is a bounce, not leaving the wall."""


@dataclass(frozen=True, slots=True)
class Contact:
    """A wall the marble touches; ``(nx, ny)`` is the unit normal from the wall to the marble."""

    wall: Wall
    gap: float
    """Distance between the marble's surface and the wall (m)."""
    nx: float
    ny: float

    @property
    def horizontal(self) -> bool:
        """Whether the wall is below or above the marble (its normal is along y)."""
        return abs(self.ny) > abs(self.nx)


class MazeGeometry:
    """The layout's walls seen from the marble: contacts, corners, wall ends."""

    def __init__(self, layout: Layout, params: ContactParams) -> None:
        self.layout = layout
        self.params = params
        # The walls' bounds unpacked once: contacts() runs a few times every camera frame.
        self._walls = tuple((wall.x_min, wall.y_min, wall.x_max, wall.y_max, wall) for wall in layout.walls)

    def contacts(self, x: float, y: float, *, within: float) -> list[Contact]:
        """The walls the marble's surface is within ``within`` of, nearest first."""
        radius = self.layout.marble_radius
        found = []
        for x_min, y_min, x_max, y_max, wall in self._walls:
            # The nearest point of the wall: min(max(x, x_min), x_max), as the builtins would pick it.
            px = x_min if x_min > x else x
            px = x_max if x_max < px else px
            py = y_min if y_min > y else y
            py = y_max if y_max < py else py
            distance = math.hypot(x - px, y - py)
            if distance - radius < within and distance > 1e-9:
                found.append(Contact(wall, distance - radius, (x - px) / distance, (y - py) / distance))
        return sorted(found, key=lambda c: c.gap)

    def in_corner(self, x: float, y: float) -> bool:
        """Touching one wall and near one across it: the inside of a corner."""
        near = self.contacts(x, y, within=self.params.corner_m)
        return any(c.gap < self.params.touch_m for c in near) and \
            any(c.horizontal for c in near) and any(not c.horizontal for c in near)

    def beyond_end(self, wall: Wall, x: float, y: float) -> bool:
        """Whether the marble's centre is past an end of the wall (along its length): it rolled off the end."""
        margin = self.params.end_margin_m
        if wall.x_max - wall.x_min >= wall.y_max - wall.y_min:
            return x < wall.x_min - margin or x > wall.x_max + margin
        return y < wall.y_min - margin or y > wall.y_max + margin


class EventKind(enum.Enum):
    CAPTURED = 'captured'
    """Came to rest in a corner."""
    CLEARED = 'cleared'
    """Moved ``clear_m`` away from where it was captured."""
    TOUCHED = 'touched'
    """Began rolling on a wall."""
    ROLLED_OFF = 'rolled_off'
    """Left the wall past its end."""
    RELEASED = 'released'
    """Left the wall along its length."""


@dataclass(frozen=True, slots=True)
class Event:
    kind: EventKind
    stamp_ns: int
    """When it happened; confirmed events (touch, release) are dated back to their beginning."""


class ContactEvents:
    """Turns a stream of observations into the task's observable events, with hysteresis and dwell.

    Both primitive recognition (where one primitive ends and the next begins) and the controllers
    (when their primitive is complete) decide by these events.
    """

    def __init__(self, geometry: MazeGeometry) -> None:
        self.geometry = geometry
        self.reset()

    def reset(self) -> None:
        """A new game, or the marble put elsewhere: nothing is known about contacts yet."""
        self.touching = False
        self.on_wall: bool | None = None
        """Confirmed (after the dwell) rolling on a wall; None until the first observation."""
        self._changed_ns = 0
        self._last_wall: Wall | None = None
        self._released_at: tuple[float, float] = (0.0, 0.0)
        self._in_corner: deque[Observation] = deque()
        self.captured_at: tuple[float, float] | None = None

    def update(self, obs: Observation) -> list[Event]:
        p = self.geometry.params
        contacts = self.geometry.contacts(obs.x, obs.y, within=p.release_m if self.touching else p.touch_m)
        events = []
        if self.on_wall is None:
            # The first sighting: within the release distance it has been on the wall (a bounce off it
            # is still rolling on it), so judge by the looser threshold.
            contacts = self.geometry.contacts(obs.x, obs.y, within=p.release_m)
            self.touching = self.on_wall = bool(contacts)
            self._changed_ns = obs.stamp_ns
        elif bool(contacts) != self.touching:
            self.touching = bool(contacts)
            self._changed_ns = obs.stamp_ns
            self._released_at = (obs.x, obs.y)
        if contacts:
            self._last_wall = contacts[0].wall
        dwell = p.touch_dwell_s if self.touching else p.release_dwell_s
        if self.on_wall != self.touching and obs.stamp_ns - self._changed_ns >= dwell * 1e9:
            self.on_wall = self.touching
            if self.touching:
                kind = EventKind.TOUCHED
            elif self._last_wall is not None and self.geometry.beyond_end(self._last_wall, *self._released_at):
                kind = EventKind.ROLLED_OFF
            else:
                kind = EventKind.RELEASED
            events.append(Event(kind, self._changed_ns))
        if self.captured_at is None:
            # Slow means a small net displacement over the dwell: it averages out vision's velocity noise
            # and a marble's small bounces in the corner, and a slow approach still counts as moving.
            if self.geometry.in_corner(obs.x, obs.y):
                self._in_corner.append(obs)
                while obs.stamp_ns - self._in_corner[0].stamp_ns > p.capture_dwell_s * 1e9 * 1.5:
                    self._in_corner.popleft()
                first = self._in_corner[0]
                held_s = (obs.stamp_ns - first.stamp_ns) / 1e9
                if held_s >= p.capture_dwell_s and math.hypot(obs.x - first.x, obs.y - first.y) < p.capture_speed * held_s:
                    self.captured_at = (obs.x, obs.y)
                    events.append(Event(EventKind.CAPTURED, obs.stamp_ns))
            else:
                self._in_corner.clear()
        elif math.hypot(obs.x - self.captured_at[0], obs.y - self.captured_at[1]) > p.clear_m:
            self.captured_at = None
            self._in_corner.clear()
            events.append(Event(EventKind.CLEARED, obs.stamp_ns))
        return events

    def capture_now(self, obs: Observation) -> bool:
        """Count a marble in a corner as captured at once: a game starts with it placed there at rest
        (its first velocity estimates still remember where it was before)."""
        if self.geometry.in_corner(obs.x, obs.y):
            self.captured_at = (obs.x, obs.y)
            return True
        return False


class ObservationAssembler:
    """Pairs each marble state with the board tilt measured at its time.

    Vision reports at 60 Hz stamped with the image's time, the driver at 240 Hz; the tilt taken is
    the last one measured at or before the image (the board was there when the picture was taken),
    or the oldest one kept (``keep_s``) for an image older than every tilt.
    """

    def __init__(self, *, keep_s: float = 0.5) -> None:
        self._keep_ns = round(keep_s * 1e9)
        self._tilts: deque[BoardTilt] = deque()

    def on_tilt(self, tilt: BoardTilt) -> None:
        if self._tilts and tilt.stamp_ns < self._tilts[-1].stamp_ns:
            self._tilts.clear()  # time went back (a bag replayed again, a simulator restarted)
        self._tilts.append(tilt)
        while self._tilts[-1].stamp_ns - self._tilts[0].stamp_ns > self._keep_ns:
            self._tilts.popleft()

    def observe(self, marble: ObjectState) -> Observation | None:
        """The observation at the marble's stamp; None while no tilt has been measured."""
        if not self._tilts:
            return None
        index = bisect.bisect_right([t.stamp_ns for t in self._tilts], marble.stamp_ns) - 1
        tilt = self._tilts[max(index, 0)]
        return Observation(marble.stamp_ns, marble.x, marble.y, marble.vx, marble.vy, tilt.x, tilt.y)


class BoardSight:
    """Which data points a maze state may select from: those whose start the marble could roll to in a straight
    line, and whose way from here does not pass over a hole.

    A point's start is usable when the segment from the state's marble position to it (the first two
    coordinates of each) meets no wall grown by the marble's radius, which its centre cannot enter, less
    ``contact_m``: a marble pressed on a wall sits on the grown wall's edge, and vision noise (about 0.4 mm)
    puts it a little inside, which must not hide the points along the same wall. A point across a wall,
    however near, is another lane: its corner, its wall, its value mean nothing here. Walls are grown as
    boxes (square corners), so a segment passing a wall's end within about 2 mm of the rounded reach of the
    marble counts as blocked too. Vectorised over points and walls (the slab test), since the selector asks
    at every decision.

    A point whose sub-goal is a place (a corner, where to leave a wall, where a guide ends, through its via
    point) is not usable either when the way from the marble there, straight as its controller takes it,
    comes within a hole's radius of the hole's centre: the marble would drop on the way. On 5 cm lanes with
    holes in their middles, a corner chosen from the lane's middle (the bottom-right one, from 7 cm left of
    the lane's end) took the marble straight over a hole; with this test the observation-only agent fell 19
    times in 240 games on six board variants, against 28 without it. Leaving a corner has no place in its
    sub-goal (a tilt and a velocity): its way is the ``clear_m`` along its exit velocity after which the
    marble has left, as its controller ends it. Judged by its start alone, a corner left towards a hole a few
    millimetres away was the commonest fall of the practising agent on the narrow layout (19 of 34 in 240
    games); with its way, 22 falls in all (observation-only: 17 against 19), on the same seeds.
    """

    def __init__(self, layout: Layout, *, contact_m: float = 0.001, contact: ContactParams = ContactParams()) -> None:
        self._leave_m = contact.clear_m
        grow = layout.marble_radius - contact_m
        bounds = np.array([(w.x_min, w.y_min, w.x_max, w.y_max) for w in layout.walls], dtype=float)
        self._low, self._high = bounds[:, :2] - grow, bounds[:, 2:] + grow
        """W x 2: each grown wall's corners."""
        self._holes = np.array([(h.x, h.y) for h in layout.holes], dtype=float).reshape(-1, 2)
        self._hole_radii = np.array([h.radius for h in layout.holes], dtype=float)

    def __call__(self, query: NDArray[np.float64], states: NDArray[np.float64],
                 sub_goals: Sequence[Mapping[str, float]]) -> NDArray[np.bool_]:
        usable = self._in_sight(query[:2], states)
        if len(self._holes) and usable.any():
            usable &= ~self._over_a_hole(query[:2], sub_goals, usable)
        return usable

    def _in_sight(self, start: NDArray[np.float64], states: NDArray[np.float64]) -> NDArray[np.bool_]:
        delta = states[:, :2] - start
        # A coordinate that does not change moves by a hair instead: from inside a wall's slab its entry and exit
        # go to -inf and +inf (inside for every t), from outside both to one side (inside for none).
        step = 1.0 / np.where(delta == 0.0, 1e-300, delta)[:, None, :]  # M x 1 x 2, against W x 2 walls
        t_low, t_high = (self._low - start) * step, (self._high - start) * step
        enter = np.minimum(t_low, t_high).max(axis=2)
        leave = np.maximum(t_low, t_high).min(axis=2)
        crossed: NDArray[np.bool_] = (np.maximum(enter, 0.0) < np.minimum(leave, 1.0)).any(axis=1)
        return ~crossed

    def _over_a_hole(self, start: NDArray[np.float64], sub_goals: Sequence[Mapping[str, float]],
                     among: NDArray[np.bool_]) -> NDArray[np.bool_]:
        """Which of the points (of those ``among``) have a way from ``start`` to their sub-goal over a hole."""
        owners, froms, tos = [], [], []
        for i, goal in enumerate(sub_goals):
            if among[i]:
                for a, b in itertools.pairwise(self._way(start, goal)):
                    owners.append(i)
                    froms.append(a)
                    tos.append(b)
        over = np.zeros(len(sub_goals), dtype=bool)
        if not owners:
            return over
        a, b = np.array(froms), np.array(tos)  # S x 2 segments, against H holes
        ab = b - a
        length2 = np.maximum((ab * ab).sum(axis=1), 1e-18)[:, None]
        t = np.clip(((self._holes[None, :, :] - a[:, None, :]) * ab[:, None, :]).sum(axis=2) / length2, 0.0, 1.0)
        nearest = a[:, None, :] + t[:, :, None] * ab[:, None, :]
        gap2 = ((nearest - self._holes[None, :, :]) ** 2).sum(axis=2)
        hit = (gap2 < self._hole_radii[None, :] ** 2).any(axis=1)
        np.logical_or.at(over, np.array(owners), hit)
        return over

    def _way(self, start: NDArray[np.float64], goal: Mapping[str, float]) -> list[tuple[float, float]]:
        """The corners of the straight way from ``start`` to where the sub-goal's primitive ends (none if unknown)."""
        x, y = float(start[0]), float(start[1])
        if 'x' in goal and 'y' in goal:
            via = [(goal['via_x'], goal['via_y'])] if 'via_x' in goal and 'via_y' in goal else []
            return [(x, y), *via, (goal['x'], goal['y'])]
        speed = math.hypot(goal.get('vx', 0.0), goal.get('vy', 0.0))
        if speed == 0.0:
            return []
        return [(x, y), (x + self._leave_m * goal['vx'] / speed, y + self._leave_m * goal['vy'] / speed)]
