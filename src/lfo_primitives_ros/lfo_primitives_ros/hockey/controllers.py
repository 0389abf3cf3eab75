"""Action generation for air hockey: one controller per primitive, from (observation, sub-goal) to a paddle trajectory.

The paper's section 5: a primitive's controller turns its sub-goal into motion with the environment
models (:mod:`lfo_primitives_ros.hockey.models`), learned from observed impacts or the simulator's
exact ones. Every state and sub-goal is on the robot's side (its goal at ``x = -length/2``); commands
are paddle trajectories in the table frame for ``arm_driver``, which keeps them inside the arm's
reach and limits whatever they ask (so a plan made within a smaller reach and gentler limits than
the driver's is followed as planned, and the models' prediction of the impact holds).

- *straight_shot*, *bank_shot*, *slow_puck* share one strike: predict the puck's path with the
  models, and take the earliest moment on it at which the paddle can be set behind the puck and
  drive through it within the reach. The puck must leave the paddle towards the sub-goal: at the
  target on the person's goal line (straight), at it by way of the side rim the sub-goal's rim point
  is on, aimed through the rim model (bank), or at the sub-goal's velocity (slow puck). The contact
  normal is along the change the impact must make to the puck's velocity, and the paddle's velocity
  along that normal is the impact model's inverse (:func:`~lfo_primitives_ros.hockey.models.paddle_velocity_for`).
  The strike is commanded as three points (set, meet, stop after the follow-through); it is
  re-timed at every observation towards the same meeting, so the command corrects for the puck
  drifting from its prediction. It completes once the puck has left the paddle (the detail gives
  the puck's velocity out), and fails when the puck cannot be reached in time, was knocked before
  the strike, or was missed.
- *defend_goal* stands on the line of the sub-goal's x between the puck and the goal, where an
  incoming puck's predicted path crosses it; it completes when the puck came off the paddle or turned
  away, and fails when the puck got past.
- *idle* rests at the sub-goal's position while the puck is away, and completes as it comes back to the
  robot's half (coming at it, or slow there).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, fields, replace
from typing import Any, Protocol

from lfo_msgs_py import frames
from lfo_msgs_py.values import OutcomeResult, PaddlePoint, PaddleTrajectory
from lfo_primitives_ros.hockey.models import (
    EnvironmentModels,
    PuckPath,
    aim_shot,
    describe_models,
    paddle_velocity_for,
    predict_path,
)
from lfo_primitives_ros.hockey.puck_model import PuckBelief
from lfo_primitives_ros.hockey.table import Table
from lfo_primitives_ros.hockey.task import KINDS, SUB_GOAL_KEYS, Observation

__all__ = ['DESCRIPTIONS', 'ControllerParams', 'HockeyController', 'Reach', 'controller_maker', 'controller_params']


_FRAME_S = 1.0 / 60.0
"""The camera's frame period: a strike drives from its set point at the last frame before it is due."""

_Step = tuple[PaddleTrajectory | None, OutcomeResult | None, str]


class Reach(Protocol):
    """Where the paddle may be commanded (the arm driver's :class:`~lfo_primitives_ros.hockey.arm_driver.Workspace`)."""

    def clamp(self, x: float, y: float) -> tuple[float, float, bool]: ...


@dataclass(frozen=True, kw_only=True)
class ControllerParams:
    max_strike_speed: float = 1.1
    """The fastest the paddle is planned to meet the puck (m/s): what the arm gives within the driver's limits."""
    min_strike_speed: float = 0.15
    """A strike slower than this is no strike (the puck would run into a paddle held still)."""
    strike_acceleration: float = 2.5
    """The paddle's acceleration (m/s^2) planned from its set point to the puck: within what the arm gives it
    (2 to 4.5 m/s^2 over the reach, by the driver's measure), so the driver follows the stroke as planned."""
    braking: float = 3.0
    """The paddle's deceleration (m/s^2) planned after the puck: the driver's ``edge_braking``, since a stroke
    stops at the reach's edge, and the driver slows a paddle that could not stop there before it arrives."""
    wind_up_m: float = 0.03
    """The least gap between paddle and puck at the set point (m)."""
    travel_speed: float = 0.8
    """The speed (m/s) a plan assumes for getting to its set point."""
    settle_s: float = 0.12
    """Time allowed beyond the travel for the paddle to arrive and settle at its set point (s)."""
    horizon_s: float = 1.5
    """How far ahead the puck's path is predicted for a meeting (s)."""
    step_s: float = 0.03
    """The spacing of the meetings considered along it (s)."""
    set_tolerance_m: float = 0.015
    """A paddle further than this from its set point when the drive is due is late (a puck at rest waits for it)."""
    pass_clearance_m: float = 0.02
    """On its way to a set point the paddle passes the puck at least this far from touching it (m)."""
    settled_speed: float = 0.15
    """... and one moving faster than this (m/s) has not settled there."""
    reach_margin_m: float = 0.01
    """Points are planned this far inside the reach, so the driver never clamps them."""
    max_shot_speed: float = 3.0
    """The fastest a shot is asked to send the puck (m/s); a sub-goal's faster speed is taken as this."""
    min_shot_speed: float = 0.8
    """A shot is not slowed below this (m/s) to be within the arm's strike: it would be no shot."""
    aim_tolerance_m: float = 0.02
    """How far from the target the models' path of an aim may cross the goal line (m)."""
    impact_tolerance: float = 0.05
    """How far from the wanted puck velocity the inverted impact model's answer may be (m/s)."""
    patience_s: float = 0.6
    """A strike that finds no meeting for this long fails (the puck cannot be reached in time)."""
    miss_s: float = 0.25
    """A strike with no contact this long after its meeting time has missed."""
    lost_s: float = 0.5
    """The puck unseen this long ends a primitive that needs it."""
    contact_margin_m: float = 0.03
    """A jump in the puck's velocity within this of the paddle's edge is the paddle's impact."""
    impact_dv: float = 0.25
    """The least change of the puck's velocity between two frames (m/s) that is an impact."""
    slow_speed: float = 0.3
    """A puck slower than this on the robot's half is back in play for it (m/s)."""
    guard_x: float = -0.85
    """Where a controller waiting for its chance keeps the paddle (m), between the puck and the goal."""
    cover_m: float = 0.16
    """How far from the goal's axis a defence goes along its line (m)."""

    def __post_init__(self) -> None:
        for item in fields(self):
            value = getattr(self, item.name)
            if item.name != 'guard_x' and not (math.isfinite(value) and value > 0):
                raise ValueError(f'{item.name} must be positive and finite, got {value}')
        if self.min_strike_speed >= self.max_strike_speed:
            raise ValueError(f'min_strike_speed {self.min_strike_speed} must be below max_strike_speed {self.max_strike_speed}')


DESCRIPTIONS = {
    'max_strike_speed': "The fastest the paddle is planned to meet the puck (m/s); keep it within the driver's max_paddle_speed.",
    'strike_acceleration': "The paddle's acceleration planned into a strike (m/s^2); within what the arm gives there.",
    'braking': "The paddle's deceleration planned after a strike (m/s^2); the driver's edge_braking.",
    'travel_speed': 'The speed (m/s) a plan assumes for getting to its set point.',
    'horizon_s': "How far ahead the puck's path is predicted for a meeting (s).",
    'max_shot_speed': 'The fastest a shot is asked to send the puck (m/s).',
    'guard_x': 'Where a waiting controller keeps the paddle along x (m, table frame).',
}
"""What each gain of :class:`ControllerParams` means, for the parameters the task binding declares."""


def controller_params(values: Mapping[str, Any]) -> ControllerParams:
    """The controllers' gains among a node's (or a file's) values as ControllerParams; the rest keep their defaults."""
    return ControllerParams(**{name: float(values[name]) for name in DESCRIPTIONS if name in values})


def controller_maker(
        table: Table, models: EnvironmentModels, reach: Reach, *, follow: Callable[[], EnvironmentModels] | None = None,
) -> Callable[[str, Mapping[str, Any]], HockeyController]:
    """The hockey controllers on ``table``, planning with ``models`` inside ``reach``, one kind at a time; with
    ``follow``, each primitive with the models it gives when the primitive begins (models that learn as the
    robot practises: see :class:`HockeyController`).

    The task binding (nodes) and the in-process agent (:func:`~lfo_primitives_ros.framework.agent.agent_from_parameters`)
    both make their controllers with it, from the same values.
    """
    return lambda kind, values: HockeyController(kind, table, models, reach, controller_params(values), follow=follow)


@dataclass(frozen=True, slots=True)
class _Strike:
    """A planned meeting of paddle and puck: where and when, the paddle's velocity there, how it gets there."""

    meet_s: float
    """When the paddle meets the puck (s, the observations' clock)."""
    set_s: float
    """When the paddle is at its set point, from where it drives through the puck."""
    setup: tuple[float, float]
    contact: tuple[float, float]
    """The paddle's centre as it meets the puck."""
    velocity: tuple[float, float]
    """The paddle's velocity as it meets the puck (m/s)."""
    stop: tuple[float, float]
    stop_s: float
    puck_out: tuple[float, float]
    """The puck's velocity the impact is to give (m/s)."""
    puck: PuckBelief
    """The puck as it was predicted at the meeting."""
    driving: bool = False
    """Whether the paddle has left its set point for the puck (the set point is no longer commanded)."""


class HockeyController:
    """The policy of one primitive kind; :meth:`begin` it with a sub-goal, then :meth:`step` every observation.

    ``follow`` gives the newest models (learned anew as practice adds samples); they are taken when a
    primitive begins, so a strike is planned and followed to its end with the models it began with.
    """

    def __init__(self, kind: str, table: Table, models: EnvironmentModels, reach: Reach, params: ControllerParams, *,
                 follow: Callable[[], EnvironmentModels] | None = None) -> None:
        if kind not in KINDS:
            raise ValueError(f'{kind!r} is not a hockey primitive; hockey has {", ".join(KINDS)}')
        self.kind = kind
        self.table = table
        self.models = models
        self._newest_models = follow
        self.reach = reach
        self.params = params
        self._contact_distance = table.puck_radius + table.mallet_radius
        self._restitution = table.mallet_restitution
        self._half_width = table.width / 2 - table.puck_radius
        self._goal: dict[str, float] = {}
        self._strike: _Strike | None = None
        self._struck = False
        """Whether the paddle has struck the puck (the primitive completes once the puck has left it)."""
        self._waiting_s: float | None = None
        self._seen: Observation | None = None
        self._paddle_velocity = (0.0, 0.0)
        """The paddle's velocity from its last two observations (m/s)."""
        self._coming = False

    # -- the protocol ---------------------------------------------------------------------------------
    def begin(self, obs: Observation, sub_goal: dict[str, float]) -> None:
        """Start towards ``sub_goal``; raises ValueError for one that lacks this kind's keys or is not finite."""
        missing = sorted(set(SUB_GOAL_KEYS[self.kind]) - set(sub_goal))
        if missing:
            raise ValueError(f'a {self.kind} sub-goal needs {", ".join(missing)}')
        if not all(math.isfinite(sub_goal[key]) for key in SUB_GOAL_KEYS[self.kind]):
            raise ValueError(f'{self.kind} sub-goal {sub_goal} is not finite')
        self._goal = dict(sub_goal)
        if self._newest_models is not None:
            self.models = self._newest_models()
        self._strike, self._struck, self._waiting_s = None, False, None
        self._seen = obs if obs.puck_seen else None
        self._paddle_velocity = (0.0, 0.0)
        self._coming = False

    def step(self, obs: Observation) -> _Step:
        """The paddle's trajectory from now, and the primitive's result once it has ended (with why)."""
        now_s = obs.stamp_ns / 1e9
        if not obs.puck_seen:
            last = self._seen
            if self.kind != 'idle' and (last is None or now_s - last.stamp_ns / 1e9 > self.params.lost_s):
                return self._hold(obs), OutcomeResult.FAILED, 'the puck is not seen'
            return self._command(obs, self._last_points(obs)), None, ''
        previous, self._seen = self._seen, obs
        if previous is not None and obs.stamp_ns > previous.stamp_ns:
            dt = (obs.stamp_ns - previous.stamp_ns) / 1e9
            self._paddle_velocity = ((obs.paddle_x - previous.paddle_x) / dt, (obs.paddle_y - previous.paddle_y) / dt)
        if self.kind == 'idle':
            return self._idle(obs)
        if self.kind == 'defend_goal':
            return self._defend(obs, previous)
        return self._strike_step(obs, previous)

    def describe(self) -> dict[str, str]:
        """What the controller plans with (its models and what they know), for ``/diagnostics``."""
        return describe_models(self.models)

    # -- idle and defence -----------------------------------------------------------------------------
    def _idle(self, obs: Observation) -> _Step:
        command = self._travel(obs, self._goal['x'], self._goal['y'])
        # Idle begins as the puck leaves the robot's half; it ends when the puck is back on it, coming or slowing.
        if obs.puck_x < 0.0 and (obs.puck_vx < -0.05 or obs.puck_speed < self.params.slow_speed):
            return command, OutcomeResult.COMPLETED, "the puck came back to the robot's half"
        return command, None, ''

    def _defend(self, obs: Observation, previous: Observation | None) -> _Step:
        line_x = self._inside(self._goal['x'], self._goal['y'])[0]
        hit = self._impact(obs, previous)
        if hit is not None:
            return self._hold(obs), OutcomeResult.COMPLETED, f'blocked: the puck left at ({hit[0]:.2f}, {hit[1]:.2f}) m/s'
        coming = obs.puck_vx < -0.05
        if coming:
            self._coming = True
        elif self._coming and obs.puck_vx > 0.05:
            return self._hold(obs), OutcomeResult.COMPLETED, 'the puck turned away from the goal'
        if obs.puck_x < line_x - self._contact_distance and coming:
            return self._hold(obs), OutcomeResult.FAILED, 'the puck got past the paddle'
        return self._block(obs, line_x, self._goal['y']), None, ''

    def _block(self, obs: Observation, line_x: float, default_y: float) -> PaddleTrajectory:
        """On the line ``x = line_x``: where the incoming puck's predicted path crosses it, else between the puck
        and the goal's centre (where a shot from the puck would pass), within ``cover_m`` of the goal's axis."""
        y = default_y
        if obs.puck_vx < -0.05 and obs.puck_x > line_x:
            path = predict_path(self.models, _puck(obs), table=self.table, horizon_s=self.params.horizon_s, until_x=line_x)
            crossing = path.crossing(line_x)
            if crossing is not None:
                y = crossing.y
        else:
            goal_x = -self.table.length / 2
            share = (line_x - goal_x) / max(obs.puck_x - goal_x, 1e-3)
            y = obs.puck_y * min(share, 1.0)
        cover = self.params.cover_m
        return self._travel(obs, line_x, min(max(y, -cover), cover))

    # -- strikes ----------------------------------------------------------------------------------------
    def _strike_step(self, obs: Observation, previous: Observation | None) -> _Step:
        p = self.params
        now_s = obs.stamp_ns / 1e9
        out = self._impact(obs, previous)
        strike = self._strike
        if out is not None and not self._struck:
            if strike is None or now_s < strike.set_s - 0.05:
                return self._hold(obs), OutcomeResult.FAILED, 'the puck was knocked before the strike'
            self._struck = True
        if self._struck:
            distance = math.hypot(obs.puck_x - obs.paddle_x, obs.puck_y - obs.paddle_y)
            if distance > self._contact_distance + 0.005:
                vx, vy = obs.puck_vx, obs.puck_vy
                aimed = f' (planned {strike.puck_out[0]:.2f}, {strike.puck_out[1]:.2f})' if strike is not None else ''
                return self._hold(obs), OutcomeResult.COMPLETED, \
                    f'the puck left the paddle at ({vx:.2f}, {vy:.2f}) m/s{aimed}'
            return self._command(obs, self._strike_points(obs)), None, ''
        if strike is not None and now_s > strike.meet_s + p.miss_s:
            return self._hold(obs), OutcomeResult.FAILED, 'missed: no contact at the meeting'
        path = predict_path(self.models, _puck(obs), table=self.table, horizon_s=p.horizon_s)
        if strike is not None:
            # The meeting planned, where the puck's newest path puts it: kept while the puck keeps to its prediction.
            strike = self._follow(obs, strike, path)
        if strike is None:
            strike = self._plan(obs, path)
        if strike is None:
            self._strike = None
            self._waiting_s = self._waiting_s if self._waiting_s is not None else now_s
            if now_s - self._waiting_s > p.patience_s:
                return self._hold(obs), OutcomeResult.FAILED, 'the puck cannot be reached in time'
            return self._guard(obs), None, ''
        self._strike, self._waiting_s = strike, None
        return self._command(obs, self._strike_points(obs)), None, ''

    def _follow(self, obs: Observation, strike: _Strike, path: PuckPath) -> _Strike | None:
        """The planned strike, adjusted to the puck's newest path; None if it cannot be made any more.

        A puck at rest waits for a paddle that is late at its set point; a moving one does not.
        """
        p = self.params
        now_s = obs.stamp_ns / 1e9
        ahead = path.at(max(strike.meet_s - now_s, 0.0))
        if ahead is None:
            return None
        at_rest = ahead.vx == 0.0 and ahead.vy == 0.0
        if not strike.driving and now_s >= strike.set_s - _FRAME_S:
            # Time to drive: from the set point, or, for a puck at rest, once the paddle has settled there.
            there = math.hypot(obs.paddle_x - strike.setup[0], obs.paddle_y - strike.setup[1]) <= p.set_tolerance_m
            if at_rest and not (there and math.hypot(*self._paddle_velocity) <= p.settled_speed):
                return _retimed(strike, now_s + _FRAME_S + (strike.meet_s - strike.set_s))
            strike = replace(strike, driving=True)
        if strike.driving and at_rest:
            # A puck at rest is met when the paddle gets there accelerating evenly from how it moves now to the
            # stroke's speed: each frame's command is then the same even stroke, not a new curve.
            speed = math.hypot(*strike.velocity)
            ux, uy = strike.velocity[0] / speed, strike.velocity[1] / speed
            left = (strike.contact[0] - obs.paddle_x) * ux + (strike.contact[1] - obs.paddle_y) * uy
            along = self._paddle_velocity[0] * ux + self._paddle_velocity[1] * uy
            if left > 0.005 and along + speed > 0.05:
                strike = _retimed(strike, now_s + 2.0 * left / (max(along, 0.0) + speed))
        if abs(ahead.x - strike.puck.x) + abs(ahead.y - strike.puck.y) < 0.003 and \
                abs(ahead.vx - strike.puck.vx) + abs(ahead.vy - strike.puck.vy) < 0.03:
            return strike
        if strike.driving:
            followed = self._meeting(ahead, strike.meet_s)
            return replace(followed, driving=True) if followed is not None else strike
        return self._meeting(ahead, strike.meet_s, lambda s: self._in_time(obs, s))

    def _in_time(self, obs: Observation, strike: _Strike) -> bool:
        """Whether the paddle can get from where it is to the strike's set point before it must drive from there."""
        p = self.params
        travel = math.hypot(strike.setup[0] - obs.paddle_x, strike.setup[1] - obs.paddle_y)
        return obs.stamp_ns / 1e9 + travel / p.travel_speed + p.settle_s <= strike.set_s

    def _plan(self, obs: Observation, path: PuckPath) -> _Strike | None:
        """The earliest meeting along the puck's predicted path the paddle can be set for in time."""
        p = self.params
        now_s = obs.stamp_ns / 1e9
        last: tuple[PuckBelief, _Strike | None] | None = None

        def in_time(strike: _Strike) -> bool:
            return self._in_time(obs, strike)

        for i in range(1, round(p.horizon_s / p.step_s) + 1):
            ahead = path.at(i * p.step_s)
            if ahead is None:
                return None
            nearest = self.reach.clamp(ahead.x, ahead.y)
            if math.hypot(nearest[0] - ahead.x, nearest[1] - ahead.y) > self._contact_distance:
                continue  # no paddle in the reach touches the puck there
            meet_s = now_s + i * p.step_s
            if ahead.vx == 0.0 and ahead.vy == 0.0:  # at rest (the path stopped): one stroke, met when the paddle can
                if last is None or last[0] != ahead:
                    last = (ahead, self._meeting(ahead, meet_s))
                strike = None if last[1] is None else _retimed(last[1], meet_s)
            else:
                strike = self._meeting(ahead, meet_s, in_time)
            if strike is not None and in_time(strike):
                return strike
        return None

    def _wanted(self, puck: PuckBelief, speed: float) -> tuple[float, float] | None:
        """The puck's velocity out of the impact for a meeting with ``puck``; None: no such shot from there."""
        goal = self._goal
        if self.kind == 'slow_puck':
            return goal['vx'], goal['vy']
        rim = 0 if self.kind == 'straight_shot' else (1 if goal['rim_y'] >= 0.0 else -1)
        aim = aim_shot(self.models, table=self.table, start=(puck.x, puck.y), target=(self.table.length / 2, goal['target_y']),
                       speed=speed, rim=rim)
        if aim.error > self.params.aim_tolerance_m:
            return None
        return aim.velocity

    def _meeting(self, puck: PuckBelief, meet_s: float,
                 ready: Callable[[_Strike], bool] | None = None) -> _Strike | None:
        """The strike meeting ``puck`` (where it will be) at ``meet_s``; None if outside the reach or the limits.

        A shot the paddle cannot give at the sub-goal's speed is tried slower (the person shoots harder
        than this arm can). Each speed is screened first by the frictionless impact along the nominal
        line (at the target, or its mirror in the rim), which costs nothing; only a stroke that fits the
        reach (and is ``ready`` in time) is asked of the models, whose aim and inverse cost milliseconds.
        """
        p = self.params
        for speed in self._shot_speeds():
            nominal = self._nominal(puck, speed)
            if nominal is None:
                continue
            screened = self._stroke(puck, meet_s, *nominal)
            if screened is None:
                continue
            if ready is not None and not ready(screened):
                return None
            wanted = self._wanted(puck, speed)
            if wanted is None:
                continue
            solution = paddle_velocity_for(self.models, puck_velocity=(puck.vx, puck.vy), wanted_out=wanted)
            if solution.error > p.impact_tolerance or solution.far:
                continue
            velocity, normal = solution.paddle_velocity, solution.normal
            strike_speed = math.hypot(*velocity)
            if not p.min_strike_speed <= strike_speed <= p.max_strike_speed or \
                    velocity[0] * normal[0] + velocity[1] * normal[1] <= 0.0:
                continue
            strike = self._stroke(puck, meet_s, velocity, normal, wanted)
            if strike is not None:
                return strike
        return None

    def _shot_speeds(self) -> tuple[float, ...]:
        """The puck speeds out of the strike to try, fastest first (a slow puck's push: its sub-goal's only)."""
        goal, p = self._goal, self.params
        if self.kind == 'slow_puck':
            return (math.hypot(goal['vx'], goal['vy']),)
        top = min(goal['speed'], p.max_shot_speed)
        return tuple(share * top for share in (1.0, 0.85, 0.7, 0.55) if share * top >= p.min_shot_speed) or (p.min_shot_speed,)

    def _nominal(self, puck: PuckBelief, speed: float) -> tuple[tuple[float, float], tuple[float, float],
                                                                 tuple[float, float]] | None:
        """The frictionless impact's paddle velocity, normal and puck velocity out along the nominal line, or None.

        Off a paddle moving at V along n, a puck arriving at v leaves at ``v + (1 + e) (V.n - v.n) n``.
        """
        goal, p = self._goal, self.params
        if self.kind == 'slow_puck':
            wx, wy = goal['vx'], goal['vy']
        else:
            target_y = goal['target_y']
            if self.kind == 'bank_shot':
                target_y = 2 * self._half_width * (1 if goal['rim_y'] >= 0.0 else -1) - target_y
            dx, dy = self.table.length / 2 - puck.x, target_y - puck.y
            norm = math.hypot(dx, dy)
            wx, wy = speed * dx / norm, speed * dy / norm
        cx, cy = wx - puck.vx, wy - puck.vy
        change = math.hypot(cx, cy)
        if change < 1e-3:
            return None
        nx, ny = cx / change, cy / change
        along = puck.vx * nx + puck.vy * ny + change / (1.0 + self._restitution)
        if not p.min_strike_speed <= along <= p.max_strike_speed:
            return None
        return (along * nx, along * ny), (nx, ny), (wx, wy)

    def _stroke(self, puck: PuckBelief, meet_s: float, velocity: tuple[float, float], normal: tuple[float, float],
                wanted: tuple[float, float]) -> _Strike | None:
        """Set point, contact and stop of a stroke meeting ``puck`` at ``velocity`` along ``normal``; None off the reach."""
        p = self.params
        speed = math.hypot(*velocity)
        ux, uy = velocity[0] / speed, velocity[1] / speed
        contact = (puck.x - normal[0] * self._contact_distance, puck.y - normal[1] * self._contact_distance)
        run = max(speed * speed / (2.0 * p.strike_acceleration), p.wind_up_m)
        setup = (contact[0] - ux * run, contact[1] - uy * run)
        brake = speed * speed / (2.0 * p.braking)
        stop = (contact[0] + ux * brake, contact[1] + uy * brake)
        past = (contact[0] + ux * 0.02, contact[1] + uy * 0.02)
        if not all(self._reachable(*point) for point in (setup, contact, past)):
            return None  # the stop may lie beyond the reach: the driver brakes there once the puck has gone
        return _Strike(meet_s=meet_s, set_s=meet_s - 2.0 * run / speed, setup=setup, contact=contact, velocity=velocity,
                       stop=stop, stop_s=meet_s + 2.0 * brake / speed, puck_out=wanted, puck=puck)

    def _strike_points(self, obs: Observation) -> list[tuple[float, float, float, float, float]]:
        """The strike's points still ahead, in absolute time: (t, x, y, vx, vy)."""
        strike = self._strike
        if strike is None:
            return self._last_points(obs)
        now_s = obs.stamp_ns / 1e9
        points = []
        if not strike.driving:
            set_s = max(strike.set_s, now_s + 0.005)
            around = self._around(obs, strike.setup)
            if around is not None:
                points.append(((now_s + set_s) / 2, *around, 0.0, 0.0))
            points.append((set_s, *strike.setup, 0.0, 0.0))
        if strike.meet_s > now_s + 0.005:
            points.append((strike.meet_s, *strike.contact, *strike.velocity))
        points.append((max(strike.stop_s, now_s + 0.01), *strike.stop, 0.0, 0.0))
        return points

    def _around(self, obs: Observation, to: tuple[float, float]) -> tuple[float, float] | None:
        """A point beside the puck to pass by on the way to ``to``, if the straight way would knock it; else None."""
        px, py = obs.paddle_x, obs.paddle_y
        dx, dy = to[0] - px, to[1] - py
        length_sq = dx * dx + dy * dy
        if length_sq < 1e-6:
            return None
        s = min(max(((obs.puck_x - px) * dx + (obs.puck_y - py) * dy) / length_sq, 0.0), 1.0)
        cx, cy = px + s * dx - obs.puck_x, py + s * dy - obs.puck_y
        clear = self._contact_distance + self.params.pass_clearance_m
        if math.hypot(cx, cy) >= clear or s in (0.0, 1.0):
            return None
        side = math.hypot(cx, cy)
        if side < 1e-6:  # straight through the centre: pass on the side away from the nearer rim
            cx, cy, side = -dy, dx, math.sqrt(length_sq)
            if (obs.puck_y + cy) * obs.puck_y > 0:
                cx, cy = -cx, -cy
        return self._inside(obs.puck_x + cx / side * (clear + 0.02), obs.puck_y + cy / side * (clear + 0.02))

    def _guard(self, obs: Observation) -> PaddleTrajectory:
        """Waiting for a chance to strike: on the guard line, blocking the puck's way to the goal."""
        return self._block(obs, self.params.guard_x, 0.0)

    # -- what every kind shares -------------------------------------------------------------------------
    def _impact(self, obs: Observation, previous: Observation | None) -> tuple[float, float] | None:
        """The puck's new velocity if it was struck by the paddle since the last observation, else None.

        A change of the puck's velocity beyond what free motion gives, with the puck at the paddle's edge.
        """
        if previous is None:
            return None
        p = self.params
        distance = math.hypot(obs.puck_x - obs.paddle_x, obs.puck_y - obs.paddle_y)
        before = math.hypot(previous.puck_x - previous.paddle_x, previous.puck_y - previous.paddle_y)
        if min(distance, before) > self._contact_distance + p.contact_margin_m:
            return None
        change = math.hypot(obs.puck_vx - previous.puck_vx, obs.puck_vy - previous.puck_vy)
        if change < p.impact_dv:
            return None
        # Leaving the paddle: its velocity relative to the paddle points away from it.
        away = (obs.puck_x - obs.paddle_x) * obs.puck_vx + (obs.puck_y - obs.paddle_y) * obs.puck_vy
        return (obs.puck_vx, obs.puck_vy) if away > -1e-9 or distance > before else None

    def _reachable(self, x: float, y: float) -> bool:
        m = self.params.reach_margin_m
        return not any(self.reach.clamp(x + dx, y + dy)[2] for dx, dy in ((0.0, 0.0), (m, 0.0), (-m, 0.0), (0.0, m), (0.0, -m)))

    def _inside(self, x: float, y: float) -> tuple[float, float]:
        cx, cy, _ = self.reach.clamp(x, y)
        return cx, cy

    def _travel(self, obs: Observation, x: float, y: float) -> PaddleTrajectory:
        """To (x, y) inside the reach, due when the paddle could be there at the plan's travel speed."""
        x, y = self._inside(x, y)
        now_s = obs.stamp_ns / 1e9
        distance = math.hypot(x - obs.paddle_x, y - obs.paddle_y) if math.isfinite(obs.paddle_x + obs.paddle_y) else 0.0
        return self._command(obs, [(now_s + max(distance / self.params.travel_speed, 0.02), x, y, 0.0, 0.0)])

    def _hold(self, obs: Observation) -> PaddleTrajectory | None:
        """Where the paddle is, at rest (nothing, if it is not known)."""
        if not math.isfinite(obs.paddle_x + obs.paddle_y):
            return None
        return self._travel(obs, obs.paddle_x, obs.paddle_y)

    def _last_points(self, obs: Observation) -> list[tuple[float, float, float, float, float]]:
        now_s = obs.stamp_ns / 1e9
        if self.kind in ('idle', 'defend_goal') or not math.isfinite(obs.paddle_x + obs.paddle_y):
            x, y = self._inside(self._goal['x'], self._goal['y']) if 'x' in self._goal else (self.params.guard_x, 0.0)
            return [(now_s + 0.1, x, y, 0.0, 0.0)]
        return [(now_s + 0.02, obs.paddle_x, obs.paddle_y, 0.0, 0.0)]

    def _command(self, obs: Observation, points: list[tuple[float, float, float, float, float]]) -> PaddleTrajectory:
        """Points in absolute time as a trajectory from the observation's stamp, every one inside the reach."""
        now_s = obs.stamp_ns / 1e9
        out = []
        last = 0.0
        for t, x, y, vx, vy in points:
            time_s = max(t - now_s, last + 1e-3)
            cx, cy, moved = self.reach.clamp(x, y)
            out.append(PaddlePoint(time_s=time_s, x=cx, y=cy, vx=0.0 if moved else vx, vy=0.0 if moved else vy))
            last = time_s
        return PaddleTrajectory(stamp_ns=obs.stamp_ns, frame_id=frames.TABLE, points=tuple(out))


def _retimed(strike: _Strike, meet_s: float) -> _Strike:
    """The same stroke met ``meet_s`` instead (a puck at rest waits for it)."""
    shift = meet_s - strike.meet_s
    return replace(strike, meet_s=meet_s, set_s=strike.set_s + shift, stop_s=strike.stop_s + shift)


def _puck(obs: Observation) -> PuckBelief:
    return PuckBelief(obs.puck_x, obs.puck_y, obs.puck_vx, obs.puck_vy)
