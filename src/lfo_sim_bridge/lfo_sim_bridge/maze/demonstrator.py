"""A scripted player that plays the maze through the knobs the way a skilled person does.

It follows one of the layout's demonstration plans, one manoeuvre at a time: it steers the marble
towards the manoeuvre's target at a comfortable speed and, where the plan says so, keeps a steady
push towards a wall so that the marble rolls along it or rests in a corner, as people do to move
fast without falling. What makes it human rather than a controller:

- it sees the board 0.2 s late (reaction delay) and extrapolates the marble's motion to now;
- it updates its hands at 60 Hz, and its hands tremble (a slow random tilt error);
- it commands the board through the knobs, so the motors' lag is part of what it copes with.

It logs which manoeuvre it intended when: the labels recognition is later checked against.

A person does not play every game alike: each plan has its route and its style (faster and riskier,
slower and more careful: settings of :class:`DemonstratorParams` that differ in that game). Given a
plan's name the demonstrator plays it every game; otherwise the layout's plans in turn, game by game.
"""

from __future__ import annotations

import dataclasses
import math
from collections import deque
from dataclasses import dataclass

import numpy as np

from lfo_primitives_ros.maze.layout import DemonstrationPlan, Layout, Manoeuvre
from lfo_primitives_ros.maze.task import tilt_for
from lfo_sim_bridge.maze.physics import MarbleState

__all__ = ['Demonstrator', 'DemonstratorParams', 'Intent']


@dataclass(frozen=True, kw_only=True)
class DemonstratorParams:
    reaction_delay_s: float = 0.2
    update_rate_hz: float = 60.0
    speed: float = 0.04
    """Typical cruising speed (m/s) along the way."""
    speed_spread: float = 0.15
    """Relative spread of the cruising speed from game to game (people have faster and slower days)."""
    slow_radius: float = 0.03
    """Within this distance of a corner the player slows down proportionally."""
    corner_approach_speed: float = 0.015
    """The slowest the player lets the marble approach a corner."""
    min_push: float = 0.08
    """A marble slower than wanted gets at least this acceleration (m/s^2) towards the target:
    people tilt harder when the marble does not move, which is how they beat stiction."""
    velocity_gain: float = 2.5
    """Acceleration asked per m/s of velocity error (1/s)."""
    max_tilt: float = 0.03
    tremor_rad: float = 5e-4
    tremor_time_s: float = 0.15
    arrive_radius: float = 0.008
    corner_radius: float = 0.005
    """A corner is reached only this close: people push the marble right into it before leaving it."""
    corner_speed: float = 0.01
    knob_ratio: float = 0.1


@dataclass(frozen=True, slots=True)
class Intent:
    """From ``time_s`` on the player intends manoeuvre ``index`` of the plan, of ``kind``."""

    time_s: float
    index: int
    kind: str


class Demonstrator:
    def __init__(self, layout: Layout, params: DemonstratorParams, rng: np.random.Generator, *,
                 plan: str = '') -> None:
        if not layout.demonstrations:
            raise ValueError(f"layout '{layout.name}' has no demonstration plan for the demonstrator to follow")
        plans = (layout.plan(plan),) if plan else layout.demonstrations
        fields = {f.name for f in dataclasses.fields(DemonstratorParams)}
        for each in plans:
            unknown = sorted({name for name, _ in each.style} - fields)
            if unknown:
                raise ValueError(f"layout '{layout.name}', plan '{each.name}': style names no demonstrator "
                                 f"setting {', '.join(unknown)} (settings: {', '.join(sorted(fields))})")
        self.layout = layout
        self._plans = plans
        self._base = params
        self._rng = rng
        self._seen: deque[tuple[float, MarbleState]] = deque()
        self._next_update_s = 0.0
        self._tremor = [0.0, 0.0]
        self._tilt = (0.0, 0.0)
        self.step = 0
        self.games = 0
        self._choose(plans[0])
        self._speed = self.params.speed
        self._from = layout.start
        self.intents: list[Intent] = []

    @property
    def plan(self) -> tuple[Manoeuvre, ...]:
        """The steps of the plan played in this game."""
        return self.played.steps

    def _choose(self, plan: DemonstrationPlan) -> None:
        self.played = plan
        self.params = dataclasses.replace(self._base, **dict(plan.style))

    def restart(self, now_s: float) -> None:
        """A new game: the next plan (or the one asked for), back to its first manoeuvre."""
        self._choose(self._plans[self.games % len(self._plans)])
        self.games += 1
        self.step = 0
        self._seen.clear()
        self._from = self.layout.start
        self._speed = self.params.speed * float(np.exp(self._rng.normal(0.0, self.params.speed_spread)))
        self._log(now_s)

    def _log(self, now_s: float) -> None:
        kind = self.plan[self.step].kind
        if not self.intents or self.intents[-1].kind != kind or self.intents[-1].index > self.step:
            self.intents.append(Intent(now_s, self.step, kind))

    def resume_at(self, now_s: float, x: float, y: float) -> None:
        """Play resumed elsewhere (after a fall): pick up the plan at the nearest manoeuvre ahead."""
        progress = self.layout.path.progress(x, y)
        ahead = [i for i, m in enumerate(self.plan) if self.layout.path.progress(*m.to) >= progress]
        self.step = ahead[0] if ahead else len(self.plan) - 1
        self._from = (x, y)
        self._seen.clear()
        self._log(now_s)

    def knobs(self, now_s: float, marble: MarbleState, *, on_board: bool) -> tuple[float, float]:
        """The knob angles now: the player's, or level (let go) while the marble is off the board, in a hand."""
        return self.act(now_s, marble) if on_board else (0.0, 0.0)

    def act(self, now_s: float, marble: MarbleState) -> tuple[float, float]:
        """The knob angles (rad) the player holds now, having seen the marble as it is now."""
        p = self.params
        self._seen.append((now_s, marble))
        if now_s >= self._next_update_s:
            self._next_update_s = now_s + 1.0 / p.update_rate_hz
            while len(self._seen) > 1 and self._seen[1][0] <= now_s - p.reaction_delay_s:
                self._seen.popleft()
            seen_s, seen = self._seen[0]
            self._tilt = self._decide(now_s, seen, now_s - seen_s)
            # Tremor: a first-order random process of standard deviation tremor_rad.
            keep = math.exp(-1.0 / p.update_rate_hz / p.tremor_time_s)
            noise = self._rng.normal(0.0, p.tremor_rad * math.sqrt(1 - keep * keep), 2)
            self._tremor = [self._tremor[i] * keep + float(noise[i]) for i in range(2)]
        tilt_x = self._tilt[0] + self._tremor[0]
        tilt_y = self._tilt[1] + self._tremor[1]
        return (tilt_x / p.knob_ratio, tilt_y / p.knob_ratio)

    def _arrived(self, manoeuvre: Manoeuvre, x: float, y: float, speed: float) -> bool:
        distance = math.hypot(manoeuvre.to[0] - x, manoeuvre.to[1] - y)
        if manoeuvre.kind == 'roll_to_corner':
            return distance < self.params.corner_radius and speed < self.params.corner_speed
        return distance < self.params.arrive_radius

    def _passed(self, manoeuvre: Manoeuvre, x: float, y: float) -> bool:
        """Whether the marble went beyond the target, seen from where the manoeuvre began."""
        if manoeuvre.kind == 'roll_to_corner':
            return False
        (tx, ty), (fx, fy) = manoeuvre.to, self._from
        return (tx - fx) * (tx - x) + (ty - fy) * (ty - y) < 0.0

    def _decide(self, now_s: float, seen: MarbleState, age_s: float) -> tuple[float, float]:
        p = self.params
        # Where the marble is now, extrapolated from what was seen.
        x, y = seen.x + seen.vx * age_s, seen.y + seen.vy * age_s
        vx, vy = seen.vx, seen.vy
        manoeuvre = self.plan[self.step]
        done = self._passed(manoeuvre, x, y) or self._arrived(manoeuvre, x, y, math.hypot(vx, vy))
        if done and self.step + 1 < len(self.plan):  # the last manoeuvre steers on into the goal
            self.step += 1
            self._from = (x, y)
            self._log(now_s)
            manoeuvre = self.plan[self.step]
        tx, ty = manoeuvre.to
        distance = math.hypot(tx - x, ty - y)
        wanted = self._speed
        if manoeuvre.kind == 'roll_to_corner':
            # Only corners are places to stop; everything else is flowed through.
            wanted = max(p.corner_approach_speed, wanted * min(1.0, distance / p.slow_radius))
        vx_want = wanted * (tx - x) / distance if distance > 1e-6 else 0.0
        vy_want = wanted * (ty - y) / distance if distance > 1e-6 else 0.0
        ax = p.velocity_gain * (vx_want - vx)
        ay = p.velocity_gain * (vy_want - vy)
        if distance > 1e-6 and math.hypot(vx, vy) < wanted:
            along = (ax * (tx - x) + ay * (ty - y)) / distance
            if along < p.min_push:
                ax += (p.min_push - along) * (tx - x) / distance
                ay += (p.min_push - along) * (ty - y) / distance
        ax += manoeuvre.press[0]
        ay += manoeuvre.press[1]
        return tilt_for(ax, ay, max_tilt=p.max_tilt)
