"""A marble rolling on a tilted board with walls and holes.

A solid sphere rolling without slipping accelerates at (5/7) g times the in-plane component of
gravity. With the board rotated about its x axis by tilt_x and then about its y axis by tilt_y,
gravity in the board frame is g (cos(tilt_x) sin(tilt_y), -sin(tilt_x)), which is
(5/7) g sin(tilt) per axis for a single-axis tilt. Rolling resistance decelerates a moving marble
by ``rolling_resistance * g``; a marble at rest stays put until the in-plane pull exceeds
``static_resistance * g`` (stiction of a real wooden board).

Walls are axis-aligned blocks; a contact pushes the marble out, reverses the normal velocity
times the restitution (wood is very inelastic, 0.1-0.4) and takes a Coulomb-friction share of the
tangential velocity. Slow contacts (a marble pressed against a wall) do not bounce, so a marble
can roll along a wall and rest in a corner. The marble falls when its centre passes over a hole.

Steps are fixed (1/1200 s by default); the noise generator is the caller's, so runs are
deterministic for a seed. Walls and holes are looked up in a grid of 1 cm cells, which keeps a
step to a few microseconds of pure Python.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from lfo_primitives_ros.maze.layout import Hole, Layout

__all__ = ['GRAVITY', 'MarbleParams', 'MarblePhysics', 'MarbleState']

GRAVITY = 9.81
_ROLLING = 5.0 / 7.0
_CELL = 0.01
_BOUNCE_SPEED = 0.01  # m/s: slower normal impacts are resting contact, not bounces


@dataclass(frozen=True, kw_only=True)
class MarbleParams:
    rolling_resistance: float = 0.004
    static_resistance: float = 0.006
    restitution: float = 0.3
    wall_friction: float = 0.1
    acceleration_noise: float = 0.0
    """Standard deviation (m/s^2) of a random in-plane acceleration added each step."""
    radius_m: float = 0.0
    """The marble's radius; 0: the layout's marble. A board variant may roll another marble than the
    one the layout (and the demonstrations) assumed: its walls and holes then meet it at another distance."""
    step_s: float = 1.0 / 1200.0

    def __post_init__(self) -> None:
        for name in ('rolling_resistance', 'static_resistance', 'restitution', 'wall_friction', 'acceleration_noise',
                     'radius_m'):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0.0):
                raise ValueError(f'{name} must be a finite non-negative number, got {value}')
        if self.restitution > 1.0:
            raise ValueError(f'restitution {self.restitution} above 1 would add energy')
        if not 0.0 < self.step_s <= 0.001:
            raise ValueError(f'step_s must be in (0, 1 ms], got {self.step_s}')


@dataclass(frozen=True, slots=True)
class MarbleState:
    x: float
    y: float
    vx: float
    vy: float


class MarblePhysics:
    """The marble's state and its fixed-step integration on one layout."""

    def __init__(self, layout: Layout, params: MarbleParams, rng: np.random.Generator | None = None) -> None:
        self.layout = layout
        self.params = params
        self._rng = rng or np.random.default_rng(0)
        self.radius = params.radius_m or layout.marble_radius
        self._x0 = -layout.width / 2
        self._y0 = -layout.height / 2
        self._nx = math.ceil(layout.width / _CELL) + 1
        self._ny = math.ceil(layout.height / _CELL) + 1
        reach = self.radius + _CELL * 1.5
        self._walls: list[tuple[tuple[float, float, float, float], ...]] = []
        self._holes: list[tuple[tuple[float, float, float, Hole], ...]] = []
        """Per cell: each nearby hole as (x, y, radius squared, hole), unpacked in the step loop."""
        for j in range(self._ny):
            for i in range(self._nx):
                cx, cy = self._x0 + (i + 0.5) * _CELL, self._y0 + (j + 0.5) * _CELL
                self._walls.append(tuple((w.x_min, w.y_min, w.x_max, w.y_max)
                                         for w in layout.walls if w.distance(cx, cy) < reach))
                self._holes.append(tuple((h.x, h.y, h.radius * h.radius, h) for h in layout.holes
                                         if math.hypot(h.x - cx, h.y - cy) < h.radius + _CELL))
        self._noise: list[float] = []
        self.x, self.y = layout.start
        self.vx = self.vy = 0.0

    @property
    def state(self) -> MarbleState:
        return MarbleState(self.x, self.y, self.vx, self.vy)

    def place(self, x: float, y: float, vx: float = 0.0, vy: float = 0.0) -> None:
        self.x, self.y, self.vx, self.vy = x, y, vx, vy

    def _noise_pair(self) -> tuple[float, float]:
        if not self._noise:
            self._noise = self._rng.normal(0.0, self.params.acceleration_noise, 2048).tolist()
        return self._noise.pop(), self._noise.pop()

    def advance(self, tilt_from: tuple[float, float], tilt_to: tuple[float, float], steps: int) -> Hole | None:
        """Advance ``steps`` fixed steps while the tilt moves linearly between the two values.

        Returns the hole the marble fell into (it stops there), or None. One call per motor
        period keeps the per-step work in local variables, which is what makes 200x real time.
        """
        p = self.params
        dt = p.step_s
        resistance = p.rolling_resistance * GRAVITY
        moving = resistance * dt
        static = p.static_resistance * GRAVITY
        static2 = static * static
        restitution_of_wall = p.restitution
        friction = p.wall_friction
        noisy = p.acceleration_noise > 0.0
        pull_x, pull_y = _ROLLING * GRAVITY, -_ROLLING * GRAVITY
        cos, sin, hypot, sqrt = math.cos, math.sin, math.hypot, math.sqrt
        r = self.radius
        r2 = r * r
        cell_size = _CELL
        x0, y0, nx_cells, ny_cells = self._x0, self._y0, self._nx, self._ny
        walls, holes = self._walls, self._holes
        x, y, vx, vy = self.x, self.y, self.vx, self.vy
        (tx0, ty0), (tx1, ty1) = tilt_from, tilt_to
        dtx, dty = tx1 - tx0, ty1 - ty0
        fallen = None
        for k in range(1, steps + 1):
            f = k / steps
            tilt_x = tx0 + dtx * f
            tilt_y = ty0 + dty * f
            ax = pull_x * cos(tilt_x) * sin(tilt_y)
            ay = pull_y * sin(tilt_x)
            if noisy:
                nx, ny = self._noise_pair()
                ax += nx
                ay += ny
            speed = hypot(vx, vy)
            if speed > moving:
                vx += (ax - resistance * vx / speed) * dt
                vy += (ay - resistance * vy / speed) * dt
            elif ax * ax + ay * ay > static2:
                vx += ax * dt
                vy += ay * dt
            else:
                vx = vy = 0.0
            x += vx * dt
            y += vy * dt

            i = int((x - x0) / cell_size)
            j = int((y - y0) / cell_size)
            if not (0 <= i < nx_cells and 0 <= j < ny_cells):
                raise RuntimeError(f'marble left the board at ({x:.4f}, {y:.4f}): the layout has no outer wall there')
            cell = j * nx_cells + i
            for x_min, y_min, x_max, y_max in walls[cell]:
                cx = x_min if x < x_min else (x_max if x > x_max else x)
                cy = y_min if y < y_min else (y_max if y > y_max else y)
                dx, dy = x - cx, y - cy
                d2 = dx * dx + dy * dy
                if d2 >= r2:
                    continue
                if d2 > 1e-18:
                    d = sqrt(d2)
                    nx, ny = dx / d, dy / d
                    depth = r - d
                else:  # centre inside the block: leave by the nearest face
                    faces = ((x - x_min, -1.0, 0.0), (x_max - x, 1.0, 0.0), (y - y_min, 0.0, -1.0), (y_max - y, 0.0, 1.0))
                    gap, nx, ny = min(faces)
                    depth = gap + r
                x += nx * depth
                y += ny * depth
                vn = vx * nx + vy * ny
                if vn < 0.0:
                    restitution = restitution_of_wall if -vn > _BOUNCE_SPEED else 0.0
                    tx, ty = vx - vn * nx, vy - vn * ny
                    vt = hypot(tx, ty)
                    impulse = -(1.0 + restitution) * vn
                    vx += impulse * nx
                    vy += impulse * ny
                    if vt > 0.0:
                        slow = min(vt, friction * impulse) / vt
                        vx -= tx * slow
                        vy -= ty * slow
            for hx, hy, hr2, hole in holes[cell]:
                if (x - hx) ** 2 + (y - hy) ** 2 < hr2:
                    fallen = hole
                    break
            if fallen is not None:
                vx = vy = 0.0
                break
        self.x, self.y, self.vx, self.vy = x, y, vx, vy
        return fallen
