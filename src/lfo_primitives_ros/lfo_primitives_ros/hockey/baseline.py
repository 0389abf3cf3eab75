"""The robot's plain hand-written player: the benchmark a learning agent has to beat.

It does what a beginner is told to do and nothing more: keep the paddle on a line in front of the
goal, between the puck and the goal, where an incoming puck will cross that line; and when a slow
puck lies within reach on the robot's half, hit it back towards the person's goal. It learns
nothing and chooses no primitive: it is the opponent the scripted person plays while there is no
agent, and the score an agent must better.

It plans paddle points in the table frame (REP 103: the robot's goal at ``x = -length/2``) for the
arm driver, which enforces the arm's limits and the workspace; the plan is remade from every new
sighting of the puck, so each point is only a short-term aim.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from lfo_msgs_py.values import PaddlePoint
from lfo_primitives_ros.hockey.puck_model import PuckBelief, PuckModel, TableGeometry, crossing

__all__ = ['BaselineParams', 'BaselinePlayer']


@dataclass(frozen=True, kw_only=True)
class BaselineParams:
    defence_x: float = -0.85
    """The line in front of the goal the paddle keeps to (m)."""
    cover: float = 0.15
    """How far from the goal's axis the paddle goes along that line (m): the goal's half width and a little."""
    return_zone_x: tuple[float, float] = (-0.80, -0.58)
    """Where a slow puck is within reach along x (m)."""
    return_zone_y: float = 0.30
    """... and across, either side of the table's axis (m)."""
    slow_speed: float = 0.5
    """A puck slower than this within reach is hit back (m/s)."""
    strike_speed: float = 1.2
    """The paddle's speed through the puck when hitting it back (m/s)."""
    wind_up: float = 0.04
    """The gap between paddle and puck before a return (m)."""
    follow_through: float = 0.08
    """How far past the puck's place the return carries on (m)."""
    travel_speed: float = 1.0
    """The speed (m/s) the plan assumes for getting somewhere, to time its points."""
    set_tolerance: float = 0.02
    """How close to its place behind the puck the paddle must be before it strikes (m)."""
    model: PuckModel | None = None
    """The player's belief of how the puck moves; None: the defaults for this table."""


class BaselinePlayer:
    """Blocks on the goal line and returns slow pucks; :meth:`plan` after every sighting of the puck."""

    MODES: tuple[str, ...] = ('guard', 'block', 'set', 'strike')

    def __init__(self, table: TableGeometry, params: BaselineParams | None = None) -> None:
        self.table = table
        self.params = params or BaselineParams()
        self.model = self.params.model or PuckModel(half_width=table.width / 2 - table.puck_radius)
        self._contact = table.puck_radius + table.mallet_radius
        self.goal_x = -table.length / 2
        if not self.goal_x < self.params.defence_x < 0.0:
            raise ValueError(f'defence_x {self.params.defence_x} m is not between the goal ({self.goal_x} m) and the centre line')
        self.mode = 'guard'
        """What the plan does: guard (stand between puck and goal), block (meet an incoming puck on the
        line), set (behind a slow puck), strike (through it)."""

    def plan(self, puck: PuckBelief | None, paddle: tuple[float, float] | None) -> list[PaddlePoint]:
        """The paddle's next points for the puck as seen (None: not seen) and the paddle where it is (x, y)."""
        p = self.params
        if puck is None or not all(math.isfinite(v) for v in (puck.x, puck.y, puck.vx, puck.vy)):
            self.mode = 'guard'
            return [self._travel(paddle, p.defence_x, 0.0)]
        in_reach = (p.return_zone_x[0] <= puck.x <= p.return_zone_x[1] and abs(puck.y) <= p.return_zone_y
                    and puck.speed < p.slow_speed)
        if in_reach and paddle is not None:
            return self._return(puck, paddle)
        if puck.vx < -0.05 and puck.x > p.defence_x:
            arrival = crossing(self.model, puck, p.defence_x, horizon_s=3.0)
            if arrival is not None:
                self.mode = 'block'
                at_s, there = arrival
                y = self._covered(there.y)
                point = self._travel(paddle, p.defence_x, y)
                return [PaddlePoint(time_s=min(point.time_s, max(at_s - 0.03, 0.02)), x=point.x, y=point.y)]
        self.mode = 'guard'
        # Between the puck and the goal's centre, on the defence line.
        share = (p.defence_x - self.goal_x) / max(puck.x - self.goal_x, 1e-3)
        return [self._travel(paddle, p.defence_x, self._covered(puck.y * min(share, 1.0)))]

    def _return(self, puck: PuckBelief, paddle: tuple[float, float]) -> list[PaddlePoint]:
        """Set behind the puck on the line from the person's goal, then drive through it."""
        p = self.params
        target = (self.table.length / 2, 0.0)
        ux, uy = target[0] - puck.x, target[1] - puck.y
        norm = math.hypot(ux, uy)
        ux, uy = ux / norm, uy / norm
        back = self._contact + p.wind_up
        setup = (puck.x - ux * back, puck.y - uy * back)
        if self.mode == 'strike' and (paddle[0] - puck.x) * ux + (paddle[1] - puck.y) * uy > 0.0:
            self.mode = 'set'  # past the puck without moving it: set again
        if math.hypot(paddle[0] - setup[0], paddle[1] - setup[1]) > p.set_tolerance and self.mode != 'strike':
            self.mode = 'set'
            return [self._travel(paddle, *setup)]
        self.mode = 'strike'
        run = back + p.follow_through
        through = (setup[0] + ux * run, setup[1] + uy * run)
        speed = p.strike_speed
        return [PaddlePoint(time_s=run / speed, x=through[0], y=through[1], vx=ux * speed, vy=uy * speed)]

    def _covered(self, y: float) -> float:
        return min(max(y, -self.params.cover), self.params.cover)

    def _travel(self, paddle: tuple[float, float] | None, x: float, y: float) -> PaddlePoint:
        """A point at (x, y), due when the paddle could be there at the plan's travel speed."""
        distance = 0.0 if paddle is None else math.hypot(x - paddle[0], y - paddle[1])
        return PaddlePoint(time_s=max(distance / self.params.travel_speed, 0.02), x=x, y=y)
