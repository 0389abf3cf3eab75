"""The scripted person at the table's +x end, who plays the robot the way a person does.

It plays with the paper's five primitives, chosen by the situation as it sees it:

- ``straight_shot``: hit the puck straight at the robot's goal;
- ``bank_shot``: the same, off a side rim: the aim is the goal's mirror image in the rim, corrected
  for the rim turning the puck (it keeps more of its speed along the rim than across it), so the
  puck comes off the rim into the goal. Most shots are bank shots, as in the paper (108 of 152);
- ``defend_goal``: the puck comes too fast to be hit, or nowhere the hand can meet it: stand on the
  line between where it will arrive and the goal, giving way as it arrives so that it comes off the
  mallet slowly enough to be played;
- ``slow_puck``: a slow puck the person cannot shoot from where it is (against a rim, behind the
  mallet's reach): push it out into the middle of their half, from where the next shot goes;
- ``idle``: the puck is on the robot's half: wait in front of the own goal.

A shot is played as a person plays it, at a moving puck as well as at one at rest: the person picks
the earliest moment their hand can be set behind the puck's predicted place in the shot zone (a puck
coming at them is met, not first stopped), sets there, and drives through the puck just in time to
meet it. The stroke's line and speed allow for the puck's own motion: the mallet's face is turned so
that the puck comes off it towards the aim (the bounce off a mallet reflects the puck's speed relative
to the mallet about the line of centres), at the speed the person meant to give it.

What makes it a person rather than a controller: it sees the puck ``reaction_delay`` late (drawn
for each look between ``reaction_delay_min_s`` and ``reaction_delay_max_s``) and extrapolates it to
now with its own model of the puck; its hand has a top speed and acceleration, so it must get there
first; and its aim is off by a random angle and its strike's speed varies. It logs each shot it took
(``shots``) and labels its play (``intents``, as :class:`lfo_msgs_py.values.IntentLabel`): the labels
recognition is later checked against.

The labels are the person's primitive instances as the issue defines them, cut where play shows it
(:class:`_InstanceLabels`): an instance ends when the person's mallet touches the puck, and the puck
crossing the centre line (or going out of play, or being put in play) separates the person's half of
play from idling. Each instance is labelled with what the person did in it: a touch made playing a
stroke (setting up for it or driving through) is that stroke's kind (straight, bank, slow puck), any
other touch a defence; from the last
touch before the puck leaves until it comes back is idle (a puck that passes the half untouched was
defended, or not). The person's decisions are not labels: a person decides when to shoot at a
moment no observer can see (a reaction time after what they saw, when their hand can make it), and
changes their mind; the labels say what was done between events an observer can see, so recognition
is checked against what it could know. Labelling never changes how the person plays.

Frame: the table frame (REP 103), x towards the person; the person's goal is at ``+length/2``, the
robot's at ``-length/2``. The person's hand never leaves their half: ``x >= mallet_radius`` (the
centre line), inside the rims by the mallet's radius.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np

from lfo_msgs_py.values import IntentLabel
from lfo_primitives_ros.hockey.puck_model import PuckBelief, PuckModel, TableGeometry, bank_direction, crossing

__all__ = ['HandTarget', 'PersonParams', 'ScriptedPerson', 'Shot']


class PlanarState(Protocol):
    """A puck or a paddle as the physics reports it: position (m) and velocity (m/s) on the table."""

    @property
    def x(self) -> float: ...
    @property
    def y(self) -> float: ...
    @property
    def vx(self) -> float: ...
    @property
    def vy(self) -> float: ...


@dataclass(frozen=True, kw_only=True)
class PersonParams:
    reaction_delay_min_s: float = 0.15
    reaction_delay_max_s: float = 0.25
    look_rate_hz: float = 60.0
    """How often the person takes a new look and reconsiders (their eyes' rate, the camera's)."""
    max_speed: float = 3.0
    """The hand's top speed (m/s)."""
    max_acceleration: float = 25.0
    """The hand's top acceleration (m/s^2)."""
    aim_noise_rad: float = 0.025
    """Standard deviation of the shot's direction about the aim."""
    strike_speed: tuple[float, float] = (1.4, 2.2)
    """Range of the hand's speed through a puck at rest in a shot (m/s); the puck leaves faster. At a moving
    puck the hand's speed is what sends the puck off at the same speed as from rest."""
    push_speed: float = 1.0
    """The hand's speed through the puck when pushing a slow puck out (m/s)."""
    shoot_below_speed: float = 2.5
    """A puck slower than this is shot (or pushed) where the hand can meet it in time; faster, it is defended."""
    slow_speed: float = 0.5
    """A puck slower than this that cannot be shot from where it goes is pushed out (m/s)."""
    mallet_restitution: float = 0.8
    """The person's feel for how the puck comes off their mallet (normal speed out / in)."""
    intercept_horizon_s: float = 1.2
    """How far ahead the person looks for a place to meet the puck (s)."""
    shot_zone_x: tuple[float, float] = (0.15, 0.78)
    """Where on x a puck can be shot from (m, the person's half); elsewhere it is pushed out first."""
    rim_margin: float = 0.06
    """A puck closer than this to a side rim is pushed out first: no room for the hand behind it (m)."""
    push_to: tuple[float, float] = (0.5, 0.0)
    """Where a pushed puck is sent (m)."""
    straight_share_centre: float = 0.35
    """Chance of a straight rather than bank shot from in front of the goal (|y| < centre_band)."""
    straight_share_side: float = 0.1
    """The same from the sides, where a bank is the natural shot."""
    centre_band: float = 0.15
    near_rim_bank_share: float = 0.65
    """Chance a bank shot goes off the rim on the puck's side of the table, rather than the far one."""
    aim_spread: float = 0.05
    """Where in the goal the person aims: uniform within +- this of its centre (m)."""
    wind_up: float = 0.07
    """How far behind the puck the hand sets before a strike (m, between mallet and puck)."""
    follow_through: float = 0.10
    """How far past the puck's place the strike carries on (m)."""
    strike_timeout_s: float = 0.6
    defence_x: float = 0.84
    """Where the person stands in front of their goal (m)."""
    give_way_distance: float = 0.18
    """A defended puck closer than this makes the hand give way along its path (m)."""
    give_way_share: float = 0.6
    """The hand gives way at this share of the puck's speed, so that the puck comes off slowly."""
    model: PuckModel | None = None
    """The person's belief of how the puck moves; None: the defaults for this table."""


@dataclass(frozen=True, slots=True)
class HandTarget:
    """Where the person's hand holds the mallet now (m) and how it moves (m/s): the physics tracks it."""

    x: float
    y: float
    vx: float
    vy: float


@dataclass(frozen=True, slots=True)
class Shot:
    """One strike the person made: when it began, its kind, and where it was aimed."""

    time_s: float
    kind: str
    puck_x: float
    puck_y: float
    direction: tuple[float, float]
    """The direction the strike was made in (with the aim's error), unit vector."""
    side: int = 0
    """For a bank shot, the rim aimed at: +1 the +y rim, -1 the -y rim."""


@dataclass(slots=True)
class _Strike:
    """A strike under way: the hand sets behind the puck, then drives through it."""

    kind: str
    side: int
    out_speed: float
    """The speed the person means the puck to leave the mallet at (m/s)."""
    started_s: float
    aim_y: float
    """Where in the goal the strike is aimed (m)."""
    error_rad: float
    """How far off the aim the person's strike goes, drawn once: a person's error is in the stroke."""
    meet_s: float = 0.0
    """When the mallet is to meet the puck (s)."""
    striking_s: float | None = None
    speed: float = 0.0
    """The hand's speed through the puck (m/s)."""
    direction: tuple[float, float] = (0.0, 0.0)
    through: tuple[float, float] = (0.0, 0.0)


@dataclass(frozen=True, slots=True)
class _Meeting:
    """How the hand is to meet the puck: where the puck will be, the stroke's line and speed, where the hand sets."""

    puck: PuckBelief
    direction: tuple[float, float]
    speed: float
    setup: tuple[float, float]


@dataclass(slots=True)
class _Hand:
    x: float
    y: float
    vx: float = 0.0
    vy: float = 0.0


@dataclass(slots=True)
class _Seen:
    time_s: float
    puck: PuckBelief | None


@dataclass(slots=True)
class _State:
    kind: str = 'idle'
    strike: _Strike | None = None
    choice: tuple[str, int] | None = None
    """The shot the person has in mind for the next chance (kind, rim): drawn once, kept until played."""
    goal: tuple[float, float] = (0.0, 0.0)
    goal_velocity: tuple[float, float] = (0.0, 0.0)
    seen: deque[_Seen] = field(default_factory=deque)


class _InstanceLabels:
    """The person's primitive instances, cut at the events an observer of the table can see.

    From the true puck and mallet at every step: a touch (the mallet within ``contact`` of the puck
    after 0.1 s apart, so that the mallet's pushes on one stroke are one touch), the puck on the
    person's half (x > 0) or not (on the robot's, or out of play). A label is stamped with its
    instance's start and given once the instance has ended, when its kind is known: the kind of what the
    person's hand was doing at the touch that ended it; or idle, from the last touch before the puck left the
    person's half (or from its leaving untouched, a defence that did not touch) until it comes back.
    """

    _TOUCH_GAP_S = 0.1

    def __init__(self, contact: float) -> None:
        self._contact = contact + 0.002  # the stiff contact's penetration, and a step of approach
        self.labels: list[IntentLabel] = []
        self._start_s = 0.0
        self._game = 0
        self._on_half = False
        self._touched = False
        """Whether the instance in progress on the person's half began at a touch."""
        self._touching_s = -math.inf

    def update(self, time_s: float, game: int, puck: PlanarState | None, paddle: PlanarState | None,
               touch_kind: str) -> None:
        if game != self._game:  # a new game: what was in progress ends with the old one
            if self._game:
                self._label(time_s, 'idle' if not self._on_half or self._touched else 'defend_goal')
            self._game, self._start_s, self._on_half, self._touched = game, time_s, False, False
        on_half = puck is not None and puck.x > 0.0
        touching = (puck is not None and paddle is not None
                    and math.hypot(puck.x - paddle.x, puck.y - paddle.y) <= self._contact)
        touch = touching and time_s - self._touching_s > self._TOUCH_GAP_S
        if touching:
            self._touching_s = time_s
        if not self._on_half:
            if on_half:
                self._label(time_s, 'idle')
                self._on_half, self._touched = True, False
        elif touch:
            self._label(time_s, touch_kind)
            self._touched = True
        elif not on_half:
            if not self._touched:  # passed untouched: it was defended (or not), never struck
                self._label(time_s, 'defend_goal')
            self._on_half = False  # after a touch: idle from the touch on

    def _label(self, time_s: float, kind: str) -> None:
        if time_s <= self._start_s:
            return  # nothing happened in it (the puck put down on the person's half as play began)
        self.labels.append(IntentLabel(stamp_ns=round(self._start_s * 1e9), game=self._game, step=len(self.labels),
                                       kind=kind))
        self._start_s = time_s


class ScriptedPerson:
    """The person's eyes, decisions and hand; :meth:`act` is called at every physics step."""

    def __init__(self, table: TableGeometry, *, params: PersonParams | None = None, seed: int = 0) -> None:
        self.table = table
        self.params = params or PersonParams()
        self.model = self.params.model or PuckModel(half_width=table.width / 2 - table.puck_radius)
        self._rng = np.random.default_rng(seed)
        p = self.params
        if not 0.0 < p.reaction_delay_min_s <= p.reaction_delay_max_s:
            raise ValueError('the reaction delay range must be positive and ordered')
        self._contact = table.puck_radius + table.mallet_radius
        self._x_min = table.mallet_radius
        self._x_max = table.length / 2 - table.mallet_radius - 0.005
        self._y_max = table.width / 2 - table.mallet_radius - 0.005
        self._hand = _Hand(p.defence_x, 0.0)
        self._state = _State(goal=(p.defence_x, 0.0))
        self._next_look_s = 0.0
        self._delay_s = self._draw_delay()
        self._last_s: float | None = None
        self._struck_s = -math.inf
        self.game = 0
        """The game being played, for the intent labels (the simulator sets it)."""
        self._labels = _InstanceLabels(self._contact)
        self.shots: list[Shot] = []
        self.knocked = 0
        """Times the mallet was found over 3 cm from where the hand held it (knocked by the puck): the hand goes on from there."""

    @property
    def kind(self) -> str:
        """The primitive the person intends now."""
        return self._state.kind

    @property
    def intents(self) -> list[IntentLabel]:
        """The labels of the person's primitive instances so far, in order (each once it has ended)."""
        return self._labels.labels

    def act(self, time_s: float, puck: PlanarState | None, paddle: PlanarState | None = None) -> HandTarget:
        """Where the hand holds the mallet at ``time_s``, given the puck as it is now (None: not on the table).

        ``paddle`` is the person's mallet as it really is: a hand pushed off its way by the puck or a
        rim feels it, so the hand continues from there.
        """
        p = self.params
        state = self._state
        state.seen.append(_Seen(time_s, None if puck is None else PuckBelief(puck.x, puck.y, puck.vx, puck.vy)))
        dt = 0.0 if self._last_s is None else min(max(time_s - self._last_s, 0.0), 0.05)
        self._last_s = time_s
        strike = state.strike
        self._labels.update(time_s, self.game, puck, paddle,
                            strike.kind if strike is not None else 'defend_goal')
        if paddle is not None and math.hypot(paddle.x - self._hand.x, paddle.y - self._hand.y) > 0.03:
            self._hand = _Hand(paddle.x, paddle.y, paddle.vx, paddle.vy)
            self.knocked += 1
        if time_s >= self._next_look_s:
            self._next_look_s = time_s + 1.0 / p.look_rate_hz
            while len(state.seen) > 1 and state.seen[1].time_s <= time_s - self._delay_s:
                state.seen.popleft()
            seen = state.seen[0]
            self._delay_s = self._draw_delay()
            now = None if seen.puck is None else self.model.predict(seen.puck, time_s - seen.time_s)
            self._decide(time_s, now, seen_s=seen.time_s)
        self._move_hand(dt)
        hand = self._hand
        return HandTarget(hand.x, hand.y, hand.vx, hand.vy)

    # -- deciding ----------------------------------------------------------------------------------
    def _draw_delay(self) -> float:
        p = self.params
        return float(self._rng.uniform(p.reaction_delay_min_s, p.reaction_delay_max_s))

    def _intend(self, kind: str) -> None:
        self._state.kind = kind

    def _decide(self, time_s: float, puck: PuckBelief | None, *, seen_s: float) -> None:
        p = self.params
        state = self._state
        if state.strike is not None:
            if puck is not None and self._continue_strike(time_s, puck, state.strike):
                return
            state.strike = None
            self._struck_s = time_s
        if seen_s < self._struck_s:
            # What the person sees is from before their stroke ended: they go back towards their
            # goal and wait to see where the puck went, still in the stroke they made.
            state.goal, state.goal_velocity = (p.defence_x, 0.0), (0.0, 0.0)
            return
        if puck is None or (puck.x < 0.0 and puck.vx <= 0.3):
            self._wait(time_s)  # the puck is the robot's, or on its way there
            return
        if puck.speed < p.shoot_below_speed and self._start_strike(time_s, puck):
            return
        if puck.vx > 0.0 or puck.x < 0.0 or puck.speed >= p.slow_speed:
            self._defend(time_s, puck)
        else:
            self._wait(time_s)

    def _wait(self, time_s: float) -> None:
        self._intend('idle')
        self._state.goal = (self.params.defence_x, 0.0)
        self._state.goal_velocity = (0.0, 0.0)

    def _defend(self, time_s: float, puck: PuckBelief) -> None:
        """Stand between the puck's arrival and the goal; give way along its path as it arrives."""
        p = self.params
        self._intend('defend_goal')
        state = self._state
        arrival = crossing(self.model, puck, p.defence_x) if puck.vx > 0.0 else None
        y = arrival[1].y if arrival is not None else puck.y
        cover = self.table.goal_width / 2 + self.table.mallet_radius
        goal_y = min(max(y, -cover), cover)
        state.goal, state.goal_velocity = (p.defence_x, goal_y), (0.0, 0.0)
        distance = math.hypot(puck.x - self._hand.x, puck.y - self._hand.y) - self._contact
        if 0.0 < distance < p.give_way_distance and puck.vx > 0.0:
            give = p.give_way_share
            state.goal = (self._x_max, goal_y + (puck.vy / puck.vx) * (self._x_max - p.defence_x))
            state.goal_velocity = (give * puck.vx, give * puck.vy)

    def _choose(self, puck: PuckBelief) -> tuple[str, int]:
        """The shot the person has in mind: straight or bank (off which rim), by where the puck is."""
        p = self.params
        straight = p.straight_share_centre if abs(puck.y) < p.centre_band else p.straight_share_side
        if self._rng.random() < straight:
            return 'straight_shot', 0
        near = 1 if puck.y >= 0.0 else -1
        return 'bank_shot', near if self._rng.random() < p.near_rim_bank_share else -near

    def _start_strike(self, time_s: float, puck: PuckBelief) -> bool:
        """Begin a shot, or a push of a slow puck, if the hand can meet the puck in time; False if it cannot."""
        p = self.params
        state = self._state
        if state.choice is None:
            state.choice = self._choose(puck)
        kind, side = state.choice
        strike = _Strike(kind=kind, side=side, out_speed=self._out_speed(float(self._rng.uniform(*p.strike_speed))),
                         started_s=time_s, aim_y=float(self._rng.uniform(-p.aim_spread, p.aim_spread)),
                         error_rad=float(self._rng.normal(0.0, p.aim_noise_rad)))
        meet_s = self._earliest_meeting(time_s, puck, strike)
        if meet_s is None and puck.speed < p.slow_speed:
            strike.kind, strike.side, strike.out_speed = 'slow_puck', 0, self._out_speed(p.push_speed)
            meet_s = self._earliest_meeting(time_s, puck, strike)
        if meet_s is None:
            return False
        strike.meet_s = meet_s
        self._intend(strike.kind)
        state.strike = strike
        self._continue_strike(time_s, puck, strike)
        return True

    def _out_speed(self, hand_speed: float) -> float:
        """The puck's speed off a mallet moving at ``hand_speed`` into it at rest."""
        return (1.0 + self.params.mallet_restitution) * hand_speed

    def _in_zone(self, kind: str, puck: PuckBelief) -> bool:
        p = self.params
        if kind == 'slow_puck':
            return puck.x >= 0.0
        return p.shot_zone_x[0] <= puck.x <= p.shot_zone_x[1] and abs(puck.y) <= self.model.half_width - p.rim_margin

    def _meeting(self, strike: _Strike, ahead: PuckBelief) -> _Meeting | None:
        """The stroke that sends the puck, as it will be (``ahead``), off towards the aim; None if the hand cannot set for it.

        The puck leaves a mallet moving at ``s`` along the line of centres ``n`` with
        ``v + (1 + e) (s - v.n) n``: for it to leave along the aim ``d`` at speed ``w``, ``n`` is
        ``w d - v`` normalised and ``s = |w d - v| / (1 + e) + v.n``.
        """
        p = self.params
        dx, dy = self._aim(strike, (ahead.x, ahead.y))
        wx, wy = strike.out_speed * dx - ahead.vx, strike.out_speed * dy - ahead.vy
        push = math.hypot(wx, wy)
        nx, ny = wx / push, wy / push
        speed = push / (1.0 + p.mallet_restitution) + ahead.vx * nx + ahead.vy * ny
        if speed <= 0.2:
            return None  # the puck would run into a hand held still
        speed = min(speed, p.max_speed)
        back = self._contact + p.wind_up
        wanted = (ahead.x - nx * back, ahead.y - ny * back)
        setup = self._inside(wanted)
        if math.hypot(setup[0] - wanted[0], setup[1] - wanted[1]) > 0.01:
            if strike.kind != 'slow_puck' or ahead.speed > 0.05:
                return None  # no room behind the puck (a rim, the end)
            # A puck at rest against a rim or the end: strike it from where the hand can be.
            nx, ny = ahead.x - setup[0], ahead.y - setup[1]
            norm = max(math.hypot(nx, ny), 1e-6)
            nx, ny = nx / norm, ny / norm
            setup = self._inside((ahead.x - nx * back, ahead.y - ny * back))
        return _Meeting(ahead, (nx, ny), speed, setup)

    def _drive_s(self, speed: float) -> float:
        """The time the hand takes from rest at its set point to the puck, accelerating to ``speed``."""
        p = self.params
        a, run = 0.8 * p.max_acceleration, p.wind_up
        if run <= speed * speed / (2.0 * a):
            return math.sqrt(2.0 * run / a)
        return speed / a + (run - speed * speed / (2.0 * a)) / speed

    def _travel_s(self, to: tuple[float, float]) -> float:
        """A generous guess of the time the hand takes to get to ``to`` and settle there."""
        p = self.params
        hand = self._hand
        distance = math.hypot(to[0] - hand.x, to[1] - hand.y)
        v, a = p.max_speed, 0.8 * p.max_acceleration
        moving = 2.0 * math.sqrt(distance / a) if distance <= v * v / a else distance / v + v / a
        return 1.2 * moving + 0.06 + 0.2 * math.hypot(hand.vx, hand.vy) / a * v

    def _earliest_meeting(self, time_s: float, puck: PuckBelief, strike: _Strike) -> float | None:
        """The earliest time the hand can be set behind the puck's place in the zone and drive through it."""
        p = self.params
        step = 0.02
        for i in range(1, round(p.intercept_horizon_s / step) + 1):
            ahead = self.model.predict(puck, i * step)
            if not self._in_zone(strike.kind, ahead):
                continue
            meeting = self._meeting(strike, ahead)
            if meeting is not None and self._travel_s(meeting.setup) + self._drive_s(meeting.speed) <= i * step:
                return time_s + i * step
        return None

    def _aim(self, strike: _Strike, puck: tuple[float, float]) -> tuple[float, float]:
        """The direction to send a puck at ``puck`` in, with the person's error: the aim is kept as the puck moves."""
        p = self.params
        goal = (-self.table.length / 2, strike.aim_y)
        if strike.kind == 'bank_shot':
            ux, uy = bank_direction(self.model, puck, goal, strike.side)
        else:
            target = goal if strike.kind == 'straight_shot' else p.push_to
            along, across = target[0] - puck[0], target[1] - puck[1]
            if math.hypot(along, across) < 0.05:  # already where a push would send it: nudge it towards the goal
                along, across = goal[0] - puck[0], goal[1] - puck[1]
            norm = math.hypot(along, across)
            ux, uy = along / norm, across / norm
        c, s = math.cos(strike.error_rad), math.sin(strike.error_rad)
        return c * ux - s * uy, s * ux + c * uy

    def _continue_strike(self, time_s: float, puck: PuckBelief, strike: _Strike) -> bool:
        """Steer the hand through the strike's phases; False once the strike is over (or given up)."""
        p = self.params
        state = self._state
        hand = self._hand
        if strike.striking_s is None:
            left_s = strike.meet_s - time_s
            if time_s - strike.started_s > 2.0 or (puck.x < 0.0 and puck.vx <= 0.0) or left_s < 0.0:
                return False  # the puck got away before the hand was set: think again
            ahead = self.model.predict(puck, left_s)
            meeting = self._meeting(strike, ahead) if self._in_zone(strike.kind, ahead) else None
            if meeting is None:
                return False
            setup, (ux, uy) = meeting.setup, meeting.direction
            # A hand on the wrong side of the puck goes round it, not through it.
            now = puck
            in_front = (hand.x - now.x) * ux + (hand.y - now.y) * uy > -self._contact
            blocked = in_front and abs((hand.x - now.x) * -uy + (hand.y - now.y) * ux) < self._contact + 0.02
            if blocked:
                nx, ny = -uy, ux
                if (hand.x - now.x) * nx + (hand.y - now.y) * ny < 0.0:
                    nx, ny = -nx, -ny
                setup = self._inside((now.x + nx * (self._contact + 0.05) - ux * 0.02,
                                      now.y + ny * (self._contact + 0.05) - uy * 0.02))
            state.goal, state.goal_velocity = setup, (0.0, 0.0)
            set_there = not blocked and math.hypot(hand.x - setup[0], hand.y - setup[1]) < 0.025
            drive_s = self._drive_s(meeting.speed)
            if set_there and puck.speed < 0.3 and left_s > drive_s:
                strike.meet_s = time_s + drive_s  # a puck at rest: no need to wait for the time planned
                left_s = drive_s
            if left_s > drive_s + 0.5 / p.look_rate_hz:
                return True
            if not set_there:
                if puck.speed < 0.3 and not blocked:
                    strike.meet_s = time_s + self._travel_s(setup) + drive_s  # late for a slow puck: it waits
                    return True
                return False  # not set in time for a moving puck: think again
            strike.striking_s = time_s
            if strike.kind != 'slow_puck':
                state.choice = None  # played: the next chance is thought of afresh
            strike.direction, strike.speed = (ux, uy), meeting.speed
            strike.through = (ahead.x + ux * p.follow_through, ahead.y + uy * p.follow_through)
            self.shots.append(Shot(time_s=time_s, kind=strike.kind, puck_x=ahead.x, puck_y=ahead.y,
                                   direction=(ux, uy), side=strike.side))
        ux, uy = strike.direction
        passed = (hand.x - strike.through[0]) * ux + (hand.y - strike.through[1]) * uy >= 0.0
        if passed or time_s - strike.striking_s > p.strike_timeout_s:
            return False
        # Along the stroke's line at the stroke's speed: the goal is the hand's foot on the line, so the
        # hand's speed is the stroke's, not what closing a distance would add.
        along = (hand.x - strike.through[0]) * ux + (hand.y - strike.through[1]) * uy
        state.goal = self._inside((strike.through[0] + ux * along, strike.through[1] + uy * along))
        state.goal_velocity = (ux * strike.speed, uy * strike.speed)
        return True

    def _inside(self, point: tuple[float, float]) -> tuple[float, float]:
        return (min(max(point[0], self._x_min), self._x_max), min(max(point[1], -self._y_max), self._y_max))

    # -- the hand ----------------------------------------------------------------------------------
    def _move_hand(self, dt: float) -> None:
        """Move towards the goal, arriving with the goal's velocity, within the hand's speed and acceleration.

        The wanted velocity is the goal's plus what closes the distance while still able to brake
        (v = sqrt(2 a d)); the hand's velocity turns towards it at no more than ``max_acceleration``.
        """
        if dt <= 0.0:
            return
        p = self.params
        hand, state = self._hand, self._state
        dx, dy = state.goal[0] - hand.x, state.goal[1] - hand.y
        distance = math.hypot(dx, dy)
        closing = min(p.max_speed, math.sqrt(2.0 * p.max_acceleration * 0.8 * distance), 20.0 * distance)
        wx, wy = state.goal_velocity
        if distance > 1e-9:
            wx, wy = wx + closing * dx / distance, wy + closing * dy / distance
        # Brake for the rims and the centre line in time, as a hand does.
        brake = 2.0 * p.max_acceleration * 0.8
        wx = min(max(wx, -math.sqrt(brake * max(hand.x - self._x_min, 0.0))), math.sqrt(brake * max(self._x_max - hand.x, 0.0)))
        wy = min(max(wy, -math.sqrt(brake * max(hand.y + self._y_max, 0.0))), math.sqrt(brake * max(self._y_max - hand.y, 0.0)))
        speed = math.hypot(wx, wy)
        if speed > p.max_speed:
            wx, wy = wx * p.max_speed / speed, wy * p.max_speed / speed
        ax, ay = (wx - hand.vx) / dt, (wy - hand.vy) / dt
        accel = math.hypot(ax, ay)
        if accel > p.max_acceleration:
            ax, ay = ax * p.max_acceleration / accel, ay * p.max_acceleration / accel
        before = (hand.vx, hand.vy)
        hand.vx += ax * dt
        hand.vy += ay * dt
        hand.x += hand.vx * dt
        hand.y += hand.vy * dt
        inside = self._inside((hand.x, hand.y))
        # A hand that still overshoots a bound stops there; the speed it had goes at the hand's deceleration.
        if inside != (hand.x, hand.y):
            change = [hand.vx - before[0], hand.vy - before[1]]
            for axis in (0, 1):
                if inside[axis] != (hand.x, hand.y)[axis]:
                    change[axis] = -math.copysign(min(abs(before[axis]), p.max_acceleration * dt), before[axis])
            scale = min(1.0, p.max_acceleration * dt / max(math.hypot(*change), 1e-12))
            hand.vx, hand.vy = before[0] + change[0] * scale, before[1] + change[1] * scale
        hand.x, hand.y = inside
