"""Primitive recognition for air hockey: the person's play cut into the five primitives, and the impacts it shows.

From what the cell observes alone: the puck and the person's paddle as vision tracks them, the
robot's paddle (its own forward kinematics), and the game events. The puck's path is split where
it kinks (:class:`ImpactFinder`): the break between two straight runs is dated where the runs meet,
and put down to whatever was there: the person's paddle, the robot's, a side rim or an end rim.
Those impacts and the puck crossing the centre line cut the person's play (at the table's +x end)
into instances, the way the person's own labels cut it (``lfo_sim_bridge.hockey.person``):

- an instance on the person's half ends at the person's paddle touching the puck, and is of the kind
  the touch shows: a paddle driving into the puck makes a shot, *straight_shot* if the puck then goes
  for the robot's goal line without a side rim, *bank_shot* if off one; *slow_puck* if it was
  slow before and is not sent at the goal; a paddle that does not drive into it *defend_goal*;
- *idle* runs from the last touch before the puck leaves the person's half (or from its leaving,
  a puck that passed untouched being *defend_goal*) until it comes back;
- a shot's kind waits for what the puck does next (a rim, the goal line, the robot's paddle), so
  instances are returned when they are known, in the order they began.

Each instance's start state is the task's state at its start, and its sub-goal what it reached,
both brought to the robot's side by :func:`~lfo_primitives_ros.hockey.task.to_robot_side` and
:func:`~lfo_primitives_ros.hockey.task.sub_goal_to_robot_side`. Recognition is causal: the same
object segments a replayed bag and live play, and every impact also gives environment-model samples
(:data:`~lfo_primitives_ros.hockey.task.MODELS`): the paddle's (both players': the robot's impacts
teach too), the side rims', and the puck's slowing between impacts, taken with :meth:`take_samples`.
"""

from __future__ import annotations

import dataclasses
import heapq
import itertools
import math
from collections import deque
from dataclasses import dataclass, field

import numpy as np

from lfo_msgs_py.values import GameEvent, GameEventKind, ObjectState, PrimitiveInstance
from lfo_primitives_ros.framework.database import ModelSample
from lfo_primitives_ros.hockey import task
from lfo_primitives_ros.hockey.table import Table

__all__ = ['END_RIM', 'PERSON_PADDLE', 'ROBOT_PADDLE', 'SIDE_RIM', 'HockeyRecognizer', 'Impact', 'ImpactFinder',
           'RecognitionParams']

_CLOCK_RESTARTED_NS = 5_000_000_000
"""An input this far behind the inputs used is on a clock that started again, not late."""

PERSON_PADDLE = 'person_paddle'
ROBOT_PADDLE = 'robot_paddle'
SIDE_RIM = 'side_rim'
END_RIM = 'end_rim'


@dataclass(frozen=True, kw_only=True)
class RecognitionParams:
    break_m: float = 0.012
    """A puck seen this far off its run's straight path (m) may have been hit (vision's noise is a few mm)."""
    min_change: float = 0.25
    """A kink changing the puck's velocity by less than this (m/s) is not an impact."""
    gap_s: float = 0.1
    """A puck unseen this long starts a new run: nothing is read into the gap."""
    touch_margin_m: float = 0.04
    """An impact within this of a paddle's edge (m, beyond the puck's and paddle's radii) is that paddle's."""
    rim_margin_m: float = 0.03
    """An impact within this of a rim (m, of where the puck's centre meets it) is the rim's."""
    touch_gap_s: float = 0.1
    """The same paddle's impacts this close together are one touch (a push over a few frames)."""
    drive_speed: float = 0.4
    """A paddle moving into the puck faster than this (m/s, along the line of centres) drives a stroke."""
    slow_speed: float = 0.7
    """A puck slower than this (m/s) struck where it cannot be shot from (below) was a slow puck pushed out."""
    push_rim_m: float = 0.05
    """A puck this close to a side rim (m, its centre from where it touches) has no room for a shot behind it."""
    push_end_m: float = 0.16
    """Nor one this close to the player's own end rim (m): behind where a player shoots from."""
    squeeze_m: float = 0.1
    """A side rim met within this of the stroke (m) is the puck squeezed along the rim, not a bank."""
    crossing_m: float = 0.01
    """The puck has crossed the centre line once this far past it (m): noise at the line is no crossing."""
    run_fit_frames: int = 8
    """Frames of a run that predict where the puck goes next."""
    after_frames: int = 6
    """Frames after a kink that fix the puck's new velocity (fewer if the next kink comes first)."""
    free_window_s: float = 0.3
    """Free-motion samples: the puck's slowing measured over windows this long of a run without impacts."""
    reorder_s: float = 0.35
    """How long an input is held to be used in stamp order (a referee's events come up to 0.3 s late)."""


@dataclass(frozen=True, slots=True)
class _Point:
    t: float
    x: float
    y: float


@dataclass(frozen=True, kw_only=True)
class Impact:
    """A kink of the puck's path: when and where the runs before and after meet, and the velocities on each."""

    time_s: float
    x: float
    y: float
    velocity_in: tuple[float, float]
    velocity_out: tuple[float, float]
    obstacle: str
    """``person_paddle``, ``robot_paddle``, ``side_rim``, ``end_rim``, or '' (none found: not used)."""
    paddle: tuple[float, float, float, float] | None = None
    """The paddle's position and velocity at the impact (a paddle's impact only)."""


def _fit(points: list[_Point], t0: float) -> tuple[np.ndarray, np.ndarray]:
    """Position at ``t0`` and velocity of the straight run through ``points`` (least squares).

    The line's closed form over plain floats: it is fitted at every sighting (a few frames), where numpy's
    general solver cost ten times as much; the stamps of a run are distinct, so the fit is never degenerate.
    """
    n = len(points)
    if n == 1:
        return np.array([points[0].x, points[0].y]), np.zeros(2)
    ts = [p.t - t0 for p in points]
    mean_t = sum(ts) / n
    mean_x = sum(p.x for p in points) / n
    mean_y = sum(p.y for p in points) / n
    stt = sum((t - mean_t) ** 2 for t in ts)
    vx = sum((t - mean_t) * (p.x - mean_x) for t, p in zip(ts, points, strict=True)) / stt
    vy = sum((t - mean_t) * (p.y - mean_y) for t, p in zip(ts, points, strict=True)) / stt
    return np.array([mean_x - vx * mean_t, mean_y - vy * mean_t]), np.array([vx, vy])


def _squared_residuals(points: list[_Point]) -> float:
    """How far ``points`` are from their own straight run (sum of squared distances, m^2)."""
    t0 = points[0].t
    a, v = _fit(points, t0)
    ax, ay, vx, vy = float(a[0]), float(a[1]), float(v[0]), float(v[1])
    return sum((p.x - ax - vx * (p.t - t0)) ** 2 + (p.y - ay - vy * (p.t - t0)) ** 2 for p in points)


_MOST_MOVED = 2
"""Sightings at a run's end that may turn out to be the next run's: those after an impact but still within
``break_m`` of the old run's line (at 1-2 m/s, the first 5-10 ms after it: half the frames that follow one)."""


def _split(before: list[_Point], after: list[_Point]) -> int:
    """How many of ``before``'s last sightings are not on its straight run but after the impact that ends it.

    A kink is found at the first sighting more than ``break_m`` off the old run's line, but the sightings
    just after an impact are nearer than that to it: left in the old run, they bend its fit towards the new
    direction (at a side rim, a 0.01 rad shallower angle in and so a learned bounce 0.014 rad too steep).
    The split that fits both runs best (least squares over the same sightings) says which they are. They
    are on neither run: a paddle pushes the puck over a few milliseconds, and a sighting during the push,
    put in the new run, made its fit 0.2 m/s too fast off a paddle.
    """
    best, best_cost = 0, _squared_residuals(before) + _squared_residuals(after)
    for moved in range(1, min(_MOST_MOVED, len(before) - 3) + 1):
        cost = _squared_residuals(before[:-moved]) + _squared_residuals(before[-moved:] + after)
        if cost < best_cost:
            best, best_cost = moved, cost
    return best


class _PaddleTrack:
    """A paddle's recent positions (m, s): where it was and how it moved at a moment."""

    def __init__(self) -> None:
        # Long enough for an idle instance (the puck is re-served after 15 s on one half) at 60 Hz.
        self._points: deque[tuple[float, float, float, float, float]] = deque(maxlen=1200)

    def add(self, t: float, x: float, y: float, vx: float = math.nan, vy: float = math.nan) -> None:
        if self._points and t <= self._points[-1][0]:
            return
        self._points.append((t, x, y, vx, vy))

    def at(self, t: float, window_s: float = 0.05) -> tuple[float, float, float, float] | None:
        """Position at ``t`` (interpolated) and velocity coming up to it: its own if given, else fitted.

        The velocity is the paddle's before ``t`` (over ``window_s``, at least the last three sightings):
        at an impact, the paddle's as it met the puck, not its recoil.
        """
        pts = self._points
        if not pts or t < pts[0][0] - window_s or t > pts[-1][0] + window_s:
            return None
        times = np.array([p[0] for p in pts])
        i = int(np.searchsorted(times, t))
        if 0 < i < len(pts):
            a, b = pts[i - 1], pts[i]
            f = (t - a[0]) / (b[0] - a[0])
            x, y = a[1] + f * (b[1] - a[1]), a[2] + f * (b[2] - a[2])
        else:
            nearest = pts[min(i, len(pts) - 1)]
            x, y = nearest[1], nearest[2]
        upto = int(np.searchsorted(times, t + 1e-6))
        before = [p for p in list(pts)[max(upto - 12, 0):upto] if p[0] >= t - window_s] or list(pts)[max(upto - 3, 0):upto]
        if len(before) < 3:
            before = list(pts)[max(upto - 3, 0):upto]
        if before and math.isfinite(before[-1][3]):
            vx, vy = float(np.mean([p[3] for p in before])), float(np.mean([p[4] for p in before]))
        elif len(before) >= 2:
            _, v = _fit([_Point(p[0], p[1], p[2]) for p in before], t)
            vx, vy = float(v[0]), float(v[1])
        else:
            vx = vy = 0.0
        return float(x), float(y), vx, vy

    def median(self, start_s: float, end_s: float) -> tuple[float, float] | None:
        """Where the paddle mostly was between two moments (the median of its positions)."""
        during = [(p[1], p[2]) for p in self._points if start_s <= p[0] <= end_s]
        if not during:
            return None
        x, y = np.median(np.array(during), axis=0)
        return float(x), float(y)


class ImpactFinder:
    """Splits the puck's path into straight runs; each kink between two is an impact, dated where they meet.

    Causal, a few frames late: a kink is known once ``after_frames`` frames of the new run have
    been seen (or the run after it ends sooner). A single stray sighting is no kink: the frame
    after it must lie off the old run too. :attr:`horizon_s` says up to when every impact is known.
    """

    def __init__(self, table: Table, params: RecognitionParams, person: _PaddleTrack, robot: _PaddleTrack) -> None:
        self.params = params
        self._half_length = table.length / 2 - table.puck_radius
        self._half_width = table.width / 2 - table.puck_radius
        self._contact = table.puck_radius + table.mallet_radius
        self._person, self._robot = person, robot
        self.run: list[_Point] = []
        """The run in progress (since the last kink or gap)."""
        self._suspect: list[_Point] = []
        self._before: list[_Point] | None = None
        """The run before a kink whose new run (``run``) is still being measured."""
        self.free_runs: list[list[_Point]] = []
        """Runs that ended, for free-motion samples (taken by the recogniser)."""

    @property
    def open_since_s(self) -> float:
        """The first sighting of the runs not yet ended (inf if none): the free motion before it is all in ``free_runs``."""
        first = self._before or self.run
        return first[0].t if first else math.inf

    @property
    def horizon_s(self) -> float:
        """Every impact before this time has been found."""
        if self._before is not None:
            return self._before[-1].t
        if self._suspect and self.run:
            return self.run[-1].t
        return self.run[-1].t if self.run else math.inf

    def reset(self) -> list[Impact]:
        """The puck was lost or put down: a kink being measured is dated from what was seen of it."""
        found = self._finish_kink()
        if len(self.run) >= 3:
            self.free_runs.append(self.run)
        self.run, self._suspect = [], []
        return found

    def add(self, point: _Point) -> list[Impact]:
        p = self.params
        found: list[Impact] = []
        last = (self._suspect or self.run or [None])[-1]
        if last is not None and point.t - last.t > p.gap_s:
            found += self.reset()
        if len(self.run) < 3 or not self._off(self.run, point):
            self._suspect = []  # a single stray sighting: dropped
            self.run.append(point)
        else:
            self._suspect.append(point)
            if len(self._suspect) >= 2:
                found += self._finish_kink()  # a kink before the last one was measured out
                self._before, self.run, self._suspect = self.run, self._suspect, []
        if self._before is not None and len(self.run) >= p.after_frames:
            found += self._finish_kink()
        return found

    def _off(self, run: list[_Point], point: _Point) -> bool:
        position, _ = _fit(run[-self.params.run_fit_frames:], point.t)
        return float(np.hypot(point.x - position[0], point.y - position[1])) > self.params.break_m

    def _finish_kink(self) -> list[Impact]:
        before, self._before = self._before, None
        if before is None:
            return []
        moved = _split(before[-self.params.run_fit_frames:], self.run[:self.params.after_frames])
        if moved:
            before = before[:-moved]  # during the impact or just after it: on neither straight run
        if len(before) >= 3:
            self.free_runs.append(before)
        after = self.run[:self.params.after_frames]
        if len(after) < 2:
            return []
        t_ref = after[0].t
        a, u = _fit(before[-self.params.run_fit_frames:], t_ref)
        b, w = _fit(after, t_ref)
        du = u - w
        if float(np.hypot(*du)) < self.params.min_change:
            return []
        # Where the two runs meet: the time (between the last frame before and the first after) they are closest.
        s = -float(np.dot(a - b, du)) / float(np.dot(du, du))
        t = min(max(t_ref + s, before[-1].t), after[0].t)
        point = a + u * (t - t_ref)
        return [self._attribute(Impact(time_s=t, x=float(point[0]), y=float(point[1]), velocity_in=(float(u[0]), float(u[1])),
                                       velocity_out=(float(w[0]), float(w[1])), obstacle=''))]

    def _attribute(self, impact: Impact) -> Impact:
        p = self.params
        reach = self._contact + p.touch_margin_m
        for name, track in ((PERSON_PADDLE, self._person), (ROBOT_PADDLE, self._robot)):
            paddle = track.at(impact.time_s)
            if paddle is not None and math.hypot(impact.x - paddle[0], impact.y - paddle[1]) <= reach:
                return dataclasses.replace(impact, obstacle=name, paddle=paddle)
        (vx_in, vy_in), (vx_out, vy_out) = impact.velocity_in, impact.velocity_out
        if abs(impact.y) >= self._half_width - p.rim_margin_m and vy_in * impact.y > 0 >= vy_out * impact.y:
            return dataclasses.replace(impact, obstacle=SIDE_RIM)
        if abs(impact.x) >= self._half_length - p.rim_margin_m and vx_in * impact.x > 0 >= vx_out * impact.x:
            return dataclasses.replace(impact, obstacle=END_RIM)
        return impact


@dataclass(slots=True)
class _Open:
    """An instance begun and not yet returned (table frame, the person's side: not yet turned)."""

    start_s: float
    puck: tuple[float, float, float, float] | None
    """The puck at the start (m, m/s); None if it was not seen."""
    paddle: tuple[float, float] | None = None
    """The person's paddle at the start, once seen."""
    kind: str | None = None
    sub_goal: dict[str, float] | None = None
    end_s: float | None = None

    @property
    def state(self) -> tuple[float, ...]:
        return () if self.puck is None or self.paddle is None else (*self.puck, *self.paddle)


@dataclass(slots=True)
class _Stroke:
    """A touch whose kind waits for what the puck does next."""

    instance: _Open
    impact: Impact
    driven: bool
    slow_before: bool
    rim: tuple[float, float] | None = None


@dataclass(slots=True)
class _Side:
    on_half: bool = False
    touched: bool = False
    """The instance in progress on the person's half began at a touch."""
    open: _Open | None = None
    last_touch_s: float = -math.inf
    strokes: list[_Stroke] = field(default_factory=list)


class HockeyRecognizer:
    """The person's instances and the impacts' samples, from observed play, one game at a time.

    Feed it :meth:`on_puck`, :meth:`on_person_paddle`, :meth:`on_robot_paddle` (any order within a
    frame: a puck sighting is used once a later one comes, or the frame's paddles) and
    :meth:`on_game_event`; each returns the instances it completed. With ``follow_games=False`` all
    play is one game from the first sighting.
    """

    def __init__(self, table: Table, params: RecognitionParams | None = None, *, source: str = 'live',
                 follow_games: bool = True) -> None:
        self.table = table
        self.params = params or RecognitionParams()
        self.source = source
        self._follow_games = follow_games
        self._game = 0 if follow_games else 1
        self._playing = not follow_games
        self._person = _PaddleTrack()
        self._robot = _PaddleTrack()
        self._finder = ImpactFinder(table, self.params, self._person, self._robot)
        self._side = _Side()
        self._queue: deque[_Open] = deque()
        self._samples: list[tuple[str, ModelSample]] = []
        """Each sample with the obstacle it came from (``''`` for free motion)."""
        self._last_puck: _Point | None = None
        self._events: list[tuple[float, Impact | str, tuple[float, float, float, float] | None]] = []
        """Impacts and centre-line crossings (``enter``, ``leave``, with the puck then) not yet acted on."""
        self._on_half_seen = False
        self._at_goal_line = False
        self._last_frame_ns = -1
        self._pending: _Point | None = None
        self._puck_velocity = (0.0, 0.0)
        self._goal_x = -table.length / 2
        self._half_width = table.width / 2 - table.puck_radius
        self._held: list[tuple[int, int, int, object]] = []
        """Inputs not yet used: (stamp, rank within a stamp: paddles, puck, event; arrival, the input)."""
        self._arrivals = itertools.count()
        self._newest_ns = -1
        self._used_ns = -1
        self.rejected = 0
        """Inputs come later than the reordering waits for, or sightings not after the previous one, ignored."""

    @property
    def game(self) -> int:
        return self._game

    def take_samples(self) -> list[ModelSample]:
        """The environment-model samples found since the last call."""
        return [sample for _, sample in self._take()]

    def take_attributed_samples(self) -> list[tuple[str, ModelSample]]:
        """The samples found since the last call, each with the obstacle it came from: ``person_paddle``,
        ``robot_paddle``, ``side_rim``, or ``''`` for free motion; with the free motion of every run that ended.

        Learning from one player's impacts needs to know whose they were, and when all of a stretch of the
        puck's path is in: every sample before :attr:`settled_s` has been given once this returns.
        """
        for run in self._finder.free_runs:
            self._free_motion(run)
        self._finder.free_runs.clear()
        return self._take()

    def _take(self) -> list[tuple[str, ModelSample]]:
        samples, self._samples = self._samples, []
        return samples

    @property
    def settled_s(self) -> float:
        """Every sample of the puck's path before this moment (s) is found: its runs have ended."""
        pending = self._pending.t if self._pending is not None else math.inf
        return min(self._finder.open_since_s, pending, self._used_ns / 1e9)

    def finish(self) -> list[PrimitiveInstance]:
        """The end of the stream: every input held is used, and what is being measured is dated from what was seen."""
        found = self._use(math.inf)
        if self._pending is not None:
            found += self._flush(round(self._pending.t * 1e9) + 1)
        if self._playing:
            self._catch_up()
        return found + self._release()

    # -- inputs ------------------------------------------------------------------------------------
    # Inputs come on separate topics, and a referee's events up to 0.3 s after what they judge: each is held
    # ``reorder_s`` and then used in the order of its stamp, so that live arrival and a bag's order agree.
    def on_person_paddle(self, state: ObjectState) -> list[PrimitiveInstance]:
        return self._hold(state.stamp_ns, 0, state)

    def on_robot_paddle(self, stamp_ns: int, x: float, y: float, vx: float, vy: float) -> list[PrimitiveInstance]:
        """The robot's paddle (m, m/s, table frame), e.g. from the arm's forward kinematics."""
        return self._hold(stamp_ns, 0, (stamp_ns, x, y, vx, vy))

    def on_puck(self, state: ObjectState) -> list[PrimitiveInstance]:
        return self._hold(state.stamp_ns, 1, state)

    def on_game_event(self, event: GameEvent) -> list[PrimitiveInstance]:
        found = self._hold(event.stamp_ns, 2, event)
        if event.kind in (GameEventKind.ENDED, GameEventKind.ABORTED):
            found += self._use(math.inf)  # nothing of the game comes after its end
        return found

    def _hold(self, stamp_ns: int, rank: int, item: object) -> list[PrimitiveInstance]:
        if stamp_ns < self._used_ns - _CLOCK_RESTARTED_NS:  # another bag, or a restarted simulator's clock
            self._held.clear()
            self._newest_ns = self._used_ns = -1
        if stamp_ns <= self._used_ns and rank != 2:
            self.rejected += 1  # later than the reordering waits for: its moment is past
            return []
        heapq.heappush(self._held, (stamp_ns, rank, next(self._arrivals), item))
        self._newest_ns = max(self._newest_ns, stamp_ns)
        return self._use(self._newest_ns - self.params.reorder_s * 1e9)

    def _use(self, until_ns: float) -> list[PrimitiveInstance]:
        found: list[PrimitiveInstance] = []
        while self._held and self._held[0][0] <= until_ns:
            stamp_ns, rank, _, item = heapq.heappop(self._held)
            self._used_ns = max(self._used_ns, stamp_ns)
            if isinstance(item, GameEvent):
                found += self._game_event(item)
            elif isinstance(item, tuple):
                self._robot.add(item[0] / 1e9, *item[1:])
            elif isinstance(item, ObjectState):
                found += self._puck(item) if rank == 1 else self._person_paddle(item)
        return found

    def _person_paddle(self, state: ObjectState) -> list[PrimitiveInstance]:
        t = state.stamp_ns / 1e9
        self._person.add(t, state.x, state.y)
        for instance in (self._side.open, *self._queue):
            if instance is not None and instance.paddle is None and abs(t - instance.start_s) <= 0.1:
                instance.paddle = (state.x, state.y)  # a paddle first seen just after the instance began
        return self._flush(state.stamp_ns)

    def _puck(self, state: ObjectState) -> list[PrimitiveInstance]:
        if state.stamp_ns <= self._last_frame_ns:
            self.rejected += 1
            return []
        found = self._flush(state.stamp_ns)
        self._pending = _Point(state.stamp_ns / 1e9, state.x, state.y)
        return found

    def _game_event(self, event: GameEvent) -> list[PrimitiveInstance]:
        found = self._flush(event.stamp_ns + 1)
        t = event.stamp_ns / 1e9
        if not self._follow_games:
            return found
        if event.kind is GameEventKind.STARTED:
            self._start(event.game, t)
        elif not self._playing:
            return found
        elif event.kind is GameEventKind.SERVED:
            found += self._out_of_play(t)
            if event.x > 0.0:
                self._enter(t, (event.x, event.y, 0.0, 0.0))
                self._on_half_seen = True
        elif event.kind in (GameEventKind.GOAL, GameEventKind.OFF_TABLE, GameEventKind.STUCK):
            found += self._out_of_play(t)
        elif event.kind in (GameEventKind.ENDED, GameEventKind.ABORTED):
            # The instance in progress was cut short by the whistle: it reached no outcome, and is dropped.
            self._catch_up()
            self._side.open = None
            found += self._release()
            self._playing = False
        return found

    # -- games -------------------------------------------------------------------------------------
    def _start(self, game: int, t: float) -> None:
        self._game = game
        self._playing = True
        self._side = _Side(open=self._open(t, None))
        self._queue.clear()
        self._finder.reset()
        self._events.clear()
        self._on_half_seen = False
        self._last_puck = None
        self._last_frame_ns = -1  # another bag, or a restarted simulator, may run on a clock from zero again

    def _catch_up(self) -> None:
        """Act on everything seen so far: what is being measured is dated from what was seen of it."""
        self._events.extend((impact.time_s, impact, None) for impact in self._finder.reset())
        self._process(math.inf)
        self._resolve_strokes(force=True)

    def _out_of_play(self, t: float) -> list[PrimitiveInstance]:
        """The puck is off the table (a goal, a re-serve): the person's half of play is over."""
        self._catch_up()
        if self._side.on_half:
            self._leave(t, None)
        self._on_half_seen = False
        self._last_puck = None
        return self._release()

    # -- frames ------------------------------------------------------------------------------------
    def _flush(self, stamp_ns: int) -> list[PrimitiveInstance]:
        """Use the pending puck sighting once its frame is complete (a later stamp has come)."""
        pending = self._pending
        if pending is None or stamp_ns <= round(pending.t * 1e9):
            return []
        self._pending = None
        self._last_frame_ns = round(pending.t * 1e9)
        if not self._playing:
            return []
        self._events.extend((impact.time_s, impact, None) for impact in self._finder.add(pending))
        self._crossing(pending)
        self._last_puck = pending
        self._process(self._finder.horizon_s)
        self._resolve_strokes(force=False)
        return self._release()

    def _process(self, until_s: float) -> None:
        """What happened up to ``until_s``, in the order it happened (impacts are found a few frames late)."""
        self._events.sort(key=lambda e: e[0])
        while self._events and self._events[0][0] <= until_s:
            t, what, puck = self._events.pop(0)
            if isinstance(what, Impact):
                self._impact(what)
            elif what == 'enter':
                self._enter(t, puck)
            elif what == 'leave':
                self._leave(t, puck)
            else:  # at the robot's goal line: where the strokes on their way there went
                for stroke in self._side.strokes:
                    if stroke.instance.kind is None and puck is not None:
                        self._settle(stroke, puck[1])

    def _crossing(self, point: _Point) -> None:
        """The puck coming onto the person's half, or leaving it, dated where it crossed the line."""
        margin = self.params.crossing_m
        if not self._on_half_seen and point.x > margin:
            self._on_half_seen = True
            t = self._cross_time(point)
            self._events.append((t, 'enter', self._puck_at(t)))
        elif self._on_half_seen and point.x < -margin:
            self._on_half_seen = False
            t = self._cross_time(point)
            self._events.append((t, 'leave', self._puck_at(t)))
        goal_line = self._goal_x + self.table.puck_radius + 0.02
        if not self._at_goal_line and point.x <= goal_line:
            self._at_goal_line = True
            self._events.append((point.t, 'goal_line', self._puck_at(point.t)))
        elif point.x > goal_line + 0.05:
            self._at_goal_line = False

    def _cross_time(self, point: _Point) -> float:
        """When the puck, now ``crossing_m`` past the centre line, was last on it: between the sightings either side.

        A puck creeping over the line is dated where it crossed, not where it was found to be past it.
        """
        seen = [*self._finder.run]
        if not seen or seen[-1] is not point:
            seen.append(point)
        if self._last_puck is not None and self._last_puck.t < seen[0].t:
            seen.insert(0, self._last_puck)
        side = point.x > 0.0
        for before, after in zip(reversed(seen[:-1]), reversed(seen[1:]), strict=True):
            if (before.x > 0.0) != side:
                return before.t + (after.t - before.t) * before.x / (before.x - after.x) if after.x != before.x \
                    else after.t
        return seen[0].t

    def _puck_at(self, t: float) -> tuple[float, float, float, float] | None:
        run = self._finder.run
        if len(run) >= 2:
            position, velocity = _fit(run[-self.params.run_fit_frames:], t)
            return float(position[0]), float(position[1]), float(velocity[0]), float(velocity[1])
        return None

    def _open(self, t: float, puck: tuple[float, float, float, float] | None) -> _Open:
        """An instance starting at ``t`` with the puck then, and the paddle then if it has been seen."""
        paddle = self._person.at(t, 0.1)
        return _Open(start_s=t, puck=puck, paddle=None if paddle is None else (paddle[0], paddle[1]))

    def _paddle_goal(self, t: float) -> dict[str, float]:
        paddle = self._person.at(t, 0.2)
        return {} if paddle is None else {'x': paddle[0], 'y': paddle[1]}

    def _rest(self, instance: _Open, end_s: float) -> dict[str, float]:
        """Where the paddle rested while the puck was away: where it mostly was."""
        rest = self._person.median(instance.start_s, end_s)
        return {} if rest is None else {'x': rest[0], 'y': rest[1]}

    # -- the person's instances ----------------------------------------------------------------------
    def _enter(self, t: float, puck: tuple[float, float, float, float] | None) -> None:
        side = self._side
        if side.on_half:
            return
        if side.open is not None:
            self._end(side.open, t, 'idle', self._rest(side.open, t))
        side.open = self._open(t, puck)
        side.on_half, side.touched = True, False

    def _leave(self, t: float, puck: tuple[float, float, float, float] | None) -> None:
        side = self._side
        side.on_half = False
        if not side.touched and side.open is not None:  # passed untouched: defended, never struck
            self._end(side.open, t, 'defend_goal', self._paddle_goal(t))
            side.open = self._open(t, puck)
        # after a touch the instance in progress is idle from the touch on

    def _impact(self, impact: Impact) -> None:
        self._sample(impact)
        if impact.obstacle == PERSON_PADDLE and self._touch(impact):
            return  # more of the same touch: it settles nothing
        for stroke in self._side.strokes:
            self._follow(stroke, impact)

    def _touch(self, impact: Impact) -> bool:
        """The person's paddle met the puck; True if it was more of the last touch (a push over a few frames)."""
        side = self._side
        if impact.time_s - side.last_touch_s <= self.params.touch_gap_s:
            side.last_touch_s = impact.time_s
            # The touch sent the puck off as it left the paddle the last time.
            if side.touched and side.open is not None and side.open.puck is not None:
                side.open.puck = (*side.open.puck[:2], *impact.velocity_out)
                for stroke in side.strokes:
                    if stroke.instance.end_s == side.open.start_s and stroke.instance.kind is None:
                        stroke.impact = dataclasses.replace(stroke.impact, velocity_out=impact.velocity_out)
            return True
        side.last_touch_s = impact.time_s
        if not side.on_half:
            return False
        assert impact.paddle is not None
        px, py, pvx, pvy = impact.paddle
        nx, ny = impact.x - px, impact.y - py
        norm = math.hypot(nx, ny) or 1.0
        slow = math.hypot(*impact.velocity_in) < self.params.slow_speed
        # A stroke drives the paddle into the puck towards the other end, or pushes a slow one off a side rim.
        off_rim = slow and abs(impact.y) >= self._half_width - self.params.push_rim_m
        driven = (pvx * nx + pvy * ny) / norm > self.params.drive_speed and (pvx < -self.params.drive_speed or off_rim)
        if side.open is not None:
            side.strokes.append(_Stroke(instance=side.open, impact=impact, driven=driven, slow_before=slow))
            side.open.end_s = impact.time_s
        side.open = _Open(start_s=impact.time_s, puck=(impact.x, impact.y, *impact.velocity_out), paddle=(px, py))
        side.touched = True
        return False

    def _follow(self, stroke: _Stroke, impact: Impact) -> None:
        """What the puck met after a stroke: a side rim is remembered; anything else settles the stroke."""
        if impact.time_s <= stroke.impact.time_s or stroke.instance.kind is not None:
            return
        if impact.obstacle == SIDE_RIM:
            if stroke.rim is None and math.hypot(impact.x - stroke.impact.x, impact.y - stroke.impact.y) > self.params.squeeze_m:
                stroke.rim = (impact.x, impact.y)
            return
        if impact.obstacle or impact.x < 0.0:  # on the robot's half, what is not a rim is the robot's paddle
            self._settle(stroke, self._target((impact.x, impact.y), impact.velocity_in))

    def _resolve_strokes(self, *, force: bool) -> None:
        """Forget settled strokes; settle all the others if ``force`` (the puck left play), from where it was last.

        A stroke is settled by what the puck meets after it (:meth:`_follow`) or by its reaching the
        robot's goal line, in the order they happened.
        """
        if force and any(stroke.instance.kind is None for stroke in self._side.strokes):
            last = self._last_puck
            puck = self._puck_at(last.t) if last is not None else None
            for stroke in self._side.strokes:
                if stroke.instance.kind is None:
                    self._settle(stroke, None if puck is None else self._target((puck[0], puck[1]), (puck[2], puck[3])))
        self._side.strokes = [s for s in self._side.strokes if s.instance.kind is None]

    def _target(self, at: tuple[float, float], velocity: tuple[float, float]) -> float | None:
        """Where the puck's path from ``at`` crosses the robot's goal line (y, m), off the side rims; None if it goes back."""
        x, y = at
        vx, vy = velocity
        if vx >= -0.05:
            return None
        dy = vy * (self._goal_x - x) / vx
        # Off the side rims on the way: fold the straight line back into the table.
        span = 2 * self._half_width
        folded = (y + dy + self._half_width) % (2 * span)
        return (folded if folded <= span else 2 * span - folded) - self._half_width

    def _settle(self, stroke: _Stroke, target_y: float | None) -> None:
        """The stroke's kind and outcome, now that what the puck did next is known."""
        impact = stroke.impact
        speed = math.hypot(*impact.velocity_out)
        if target_y is None:  # it never went for the goal line: where the stroke sent it, off the side rims
            target_y = self._target((impact.x, impact.y), impact.velocity_out)
        if not stroke.driven:
            kind, goal = 'defend_goal', {'x': impact.paddle[0], 'y': impact.paddle[1]} if impact.paddle else {}
        elif stroke.slow_before and self._no_room(impact):
            kind, goal = 'slow_puck', {'vx': impact.velocity_out[0], 'vy': impact.velocity_out[1]}
        elif stroke.rim is not None:
            kind = 'bank_shot'
            goal = {'target_y': target_y if target_y is not None else math.nan, 'rim_x': stroke.rim[0],
                    'rim_y': stroke.rim[1], 'speed': speed}
        else:
            kind, goal = 'straight_shot', {'target_y': target_y if target_y is not None else math.nan, 'speed': speed}
        self._end(stroke.instance, impact.time_s, kind, goal)

    def _no_room(self, impact: Impact) -> bool:
        """Whether the puck was where a player cannot shoot from: against a side rim, by their own end, or sent back."""
        p = self.params
        return (abs(impact.y) >= self._half_width - p.push_rim_m or impact.x >= self.table.length / 2 - self.table.puck_radius
                - p.push_end_m or impact.velocity_out[0] >= 0.0)

    def _end(self, instance: _Open, t: float, kind: str, sub_goal: dict[str, float]) -> None:
        instance.kind, instance.sub_goal, instance.end_s = kind, sub_goal, t
        if instance not in self._queue:
            self._queue.append(instance)

    def _release(self) -> list[PrimitiveInstance]:
        """Instances known, in the order they began; one whose start or outcome was not seen is dropped."""
        found = []
        pending = [s.instance for s in self._side.strokes]
        waiting = min((i.start_s for i in pending), default=math.inf)
        ready = sorted((i for i in self._queue if i.start_s < waiting), key=lambda i: i.start_s)
        for instance in ready:
            self._queue.remove(instance)
            assert instance.kind is not None and instance.sub_goal is not None and instance.end_s is not None
            if instance.end_s <= instance.start_s or len(instance.state) != 6:
                continue
            goal = task.sub_goal_to_robot_side(instance.sub_goal)
            if set(goal) != set(task.SUB_GOAL_KEYS[instance.kind]) or not all(map(math.isfinite, goal.values())):
                continue
            s = instance.state
            start = task.to_robot_side(task.Observation(stamp_ns=round(instance.start_s * 1e9), puck_x=s[0], puck_y=s[1],
                                                        puck_vx=s[2], puck_vy=s[3], paddle_x=s[4], paddle_y=s[5]))
            found.append(PrimitiveInstance(kind=instance.kind, start_state=start.state, sub_goal=goal, source=self.source,
                                           game=self._game, start_ns=round(instance.start_s * 1e9),
                                           end_ns=round(instance.end_s * 1e9)))
        return found

    # -- environment-model samples ---------------------------------------------------------------------
    def _sample(self, impact: Impact) -> None:
        stamp_ns = round(impact.time_s * 1e9)

        def add(model: str, inputs: tuple[float, ...], outputs: tuple[float, ...]) -> None:
            if all(map(math.isfinite, (*inputs, *outputs))):
                sample = ModelSample(model=model, inputs=inputs, outputs=outputs, source=self.source, game=self._game,
                                     stamp_ns=stamp_ns)
                self._samples.append((impact.obstacle, sample))

        (vx_in, vy_in), (vx_out, vy_out) = impact.velocity_in, impact.velocity_out
        if impact.obstacle in (PERSON_PADDLE, ROBOT_PADDLE) and impact.paddle is not None:
            px, py, pvx, pvy = impact.paddle
            nx, ny = impact.x - px, impact.y - py
            norm = math.hypot(nx, ny)
            if norm > 1e-6:
                nx, ny = nx / norm, ny / norm
                tx, ty = -ny, nx
                add('paddle_impact', (vx_in * nx + vy_in * ny, vx_in * tx + vy_in * ty, pvx * nx + pvy * ny,
                                      pvx * tx + pvy * ty), (vx_out * nx + vy_out * ny, vx_out * tx + vy_out * ty))
        elif impact.obstacle == SIDE_RIM:
            add('rim_impact', (math.hypot(vx_in, vy_in), math.atan2(abs(vy_in), abs(vx_in))),
                (math.hypot(vx_out, vy_out), math.atan2(abs(vy_out), abs(vx_out))))
        for run in self._finder.free_runs:
            self._free_motion(run)
        self._finder.free_runs.clear()

    def _free_motion(self, run: list[_Point]) -> None:
        """The puck's slowing along a run without impacts, over windows of ``free_window_s``."""
        window = self.params.free_window_s
        start = 0
        while start < len(run):
            end = start
            while end < len(run) and run[end].t - run[start].t < window:
                end += 1
            points = run[start:end]
            start = end
            if len(points) < 12 or points[-1].t - points[0].t < 0.8 * window:
                continue
            t0 = (points[0].t + points[-1].t) / 2
            t = np.array([q.t - t0 for q in points])
            xy = np.array([(q.x, q.y) for q in points])
            _, velocity = _fit(points, t0)
            speed = float(np.hypot(*velocity))
            if speed < 0.2:
                continue
            along = xy @ (velocity / speed)
            c2, c1, _ = np.polyfit(t, along, 2)
            self._samples.append(('', ModelSample(model='free_motion', inputs=(float(c1),), outputs=(float(-2.0 * c2),),
                                                  source=self.source, game=self._game, stamp_ns=round(t0 * 1e9))))
