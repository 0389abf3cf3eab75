"""A player's model of the puck: where it will be, with the side rims' reflections.

Both players of the cell (the scripted person and the robot's hand-written baseline) predict the
puck the way a person does: it slides straight, slowing a little, and comes off a side rim at the
mirror angle, losing some speed (less along the rim than across it). It is a belief, not the
simulator's physics: its values are each player's own parameters, so a player may misjudge a table
the way people do, and the simulator's MuJoCo model stays the only truth.

Table frame (REP 103): x along the table towards the person's end, y to the robot's left; the side
rims are at ``y = +-half_width`` for the puck's centre.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Protocol

__all__ = ['PuckBelief', 'PuckModel', 'TableGeometry', 'bank_direction', 'crossing']


class TableGeometry(Protocol):
    """What a player needs of the table (``lfo_primitives_ros.hockey.table.Table`` has it), m."""

    @property
    def length(self) -> float: ...
    @property
    def width(self) -> float: ...
    @property
    def goal_width(self) -> float: ...
    @property
    def puck_radius(self) -> float: ...
    @property
    def mallet_radius(self) -> float: ...


@dataclass(frozen=True, slots=True)
class PuckBelief:
    """Where a player believes the puck is (m) and how it moves (m/s)."""

    x: float
    y: float
    vx: float
    vy: float

    @property
    def speed(self) -> float:
        return math.hypot(self.vx, self.vy)


@dataclass(frozen=True, kw_only=True)
class PuckModel:
    """Sliding with linear damping between side rims that reflect with restitution.

    ``half_width`` is how far the puck's centre can go from the table's axis (the table's half
    width less the puck's radius).
    """

    half_width: float
    damping: float = 0.25
    """Speed lost per second, as a fraction (1/s)."""
    restitution_normal: float = 0.8
    restitution_tangential: float = 0.84

    def predict(self, puck: PuckBelief, dt: float) -> PuckBelief:
        """The puck ``dt`` seconds on (``dt`` >= 0), off the side rims as often as it meets them."""
        x, y, vx, vy = puck.x, puck.y, puck.vx, puck.vy
        remaining = max(dt, 0.0)
        for _ in range(8):  # a puck crosses the table's width at most a few times within a prediction
            scale = self._travel(remaining)
            wall = self.half_width if vy > 0 else -self.half_width
            if vy == 0.0 or (wall - y) / vy >= scale:
                break
            fraction = (wall - y) / vy  # the undamped time to the rim, in travel units
            elapsed = self._time_for(fraction)
            x, y = x + vx * fraction, wall
            decay = math.exp(-self.damping * elapsed)
            vx, vy = vx * decay * self.restitution_tangential, -vy * decay * self.restitution_normal
            remaining -= elapsed
        scale = self._travel(remaining)
        decay = math.exp(-self.damping * remaining)
        return PuckBelief(x + vx * scale, min(max(y + vy * scale, -self.half_width), self.half_width), vx * decay, vy * decay)

    def _travel(self, dt: float) -> float:
        """Distance travelled in ``dt`` per unit of initial speed under linear damping (s)."""
        return dt if self.damping == 0.0 else (1.0 - math.exp(-self.damping * dt)) / self.damping

    def _time_for(self, travel: float) -> float:
        """The inverse of :meth:`_travel`; infinite when the puck stops before it gets that far."""
        if self.damping == 0.0:
            return travel
        left = 1.0 - self.damping * travel
        return -math.log(left) / self.damping if left > 0.0 else math.inf


def crossing(model: PuckModel, puck: PuckBelief, x_line: float, *, horizon_s: float = 2.0,
             step_s: float = 0.01) -> tuple[float, PuckBelief] | None:
    """When (s from now) and how the puck reaches the line ``x = x_line``; None if not within ``horizon_s``."""
    if (x_line - puck.x) * puck.vx <= 0.0:
        return None
    t = 0.0
    while t < horizon_s:
        t += step_s
        ahead = model.predict(puck, t)
        if (x_line - ahead.x) * puck.vx <= 0.0:
            return t, ahead
        if ahead.speed < 0.05:
            return None
    return None


def bank_direction(model: PuckModel, start: tuple[float, float], target: tuple[float, float], side: int) -> tuple[float, float]:
    """The unit direction to send a puck from ``start`` so that it comes off the side rim ``side``
    (+1: the +y rim, -1: the -y rim) and reaches ``target``.

    The rim turns the direction as well as mirroring it: the speed across it keeps
    ``restitution_normal``, along it ``restitution_tangential``, so the way out is steeper or
    flatter than the way in, and the aim allows for it.
    """
    wall = model.half_width * (1 if side > 0 else -1)
    across_in = abs(wall - start[1])
    across_out = abs(wall - target[1])
    stretch = model.restitution_tangential / model.restitution_normal
    along = target[0] - start[0]
    dy = math.copysign(across_in + stretch * across_out, wall - start[1] if wall != start[1] else side)
    norm = math.hypot(along, dy)
    return along / norm, dy / norm
