"""A constant-velocity Kalman filter for an object moving on a plane.

With a position measurement and white-noise acceleration, the x and y axes are independent, so
each is a two-state filter in scalars: a few microseconds per update, where numpy's small-matrix
overhead would cost more than the whole tracking step is allowed to.

A constant-velocity model smooths through what it does not model: a marble reversing off a wall
or a puck struck by a paddle changes velocity within one frame, and a filter that averages the
new measurements with the old velocity lags for several frames (a whole reversal's worth of
velocity error in the first, and position errors twice those of a straight run). Such a
measurement lies far outside the spread the filter predicts for it, which constant motion under
the modelled accelerations seldom does. So, with ``d`` the innovation's Mahalanobis distance over
both axes and ``g`` the ``impact_gate``:

- ``d > g``: an impact. The filter restarts from this measurement and the one before, with the
  velocity between them and the spread two measurements give it; if those two straddle the impact,
  the next measurement contradicts that velocity in turn and restarts it from two taken after it.
  A false alarm costs one velocity from two measurements, not a wrong one.
- ``g / 6 < d <= g``: possibly an impact just before the frame (a small innovation then) or a
  manoeuvre the model does not cover. The predicted spread is widened until the measurement lies
  at ``g / 6``, so the filter follows it instead of lagging behind it for frames. Constant motion
  seldom gets there: the modelled accelerations make the predicted spread several times the
  innovations of a steady run.

Measured on a marble driven into the walls while the board tilts at the driver's 0.5 rad/s
(test/lfo_vision/test_impacts.py: restitution 0.3 and 0.6, 0.05-0.5 m/s): without this the two
frames after an impact had up to 0.63 mm of position error against 0.17 mm on straight runs, and
0.02-0.03 m/s of velocity error; with ``g = 3``, 0.16 mm and 0.008 m/s, straight runs unchanged.
A gate of 0 turns both off.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

__all__ = ['ConstantVelocityFilter']


@dataclass
class _Axis:
    p: float
    v: float
    ppp: float
    ppv: float
    pvv: float


class ConstantVelocityFilter:
    """Position (m) and velocity (m/s) in x and y, with their covariances."""

    def __init__(self, *, acceleration_noise: float, measurement_noise: float, initial_velocity_std: float,
                 impact_gate: float = 0.0) -> None:
        self._q = acceleration_noise**2
        self._r = measurement_noise**2
        self._v0 = initial_velocity_std**2
        self._gate2 = impact_gate**2 if impact_gate > 0 else math.inf
        self._widen2 = self._gate2 / 36
        self._axes: list[_Axis] | None = None
        self._last: tuple[float, float, float] = (0.0, 0.0, 0.0)
        """The last measurement (x, y) and the time (s) from the one before it."""

    @property
    def initialised(self) -> bool:
        return self._axes is not None

    def reset(self) -> None:
        self._axes = None

    def predict_position(self, dt: float) -> tuple[float, float]:
        assert self._axes is not None
        return (self._axes[0].p + self._axes[0].v * dt, self._axes[1].p + self._axes[1].v * dt)

    def update(self, x: float, y: float, dt: float) -> bool:
        """Advance ``dt`` seconds and fuse a measured position; True if it was taken for an impact (a restart)."""
        if self._axes is None:
            self._axes = [_Axis(z, 0.0, self._r, 0.0, self._v0) for z in (x, y)]
            self._last = (x, y, dt)
            return False
        q, r = self._q, self._r
        predicted = []
        distance2 = 0.0
        for axis, z in zip(self._axes, (x, y), strict=True):
            # Predict: F = [[1, dt], [0, 1]], Q for white-noise acceleration.
            p = axis.p + axis.v * dt
            ppp = axis.ppp + 2 * dt * axis.ppv + dt * dt * axis.pvv + q * dt**4 / 4
            ppv = axis.ppv + dt * axis.pvv + q * dt**3 / 2
            pvv = axis.pvv + q * dt * dt
            s = ppp + r
            distance2 += (z - p) ** 2 / s
            predicted.append((p, ppp, ppv, pvv, s))
        last_x, last_y, _ = self._last
        self._last = (x, y, dt)
        if distance2 > self._gate2 and dt > 0:
            # Restart from the last two measurements: the velocity between them, with the spread two
            # measurements give it, so that if they straddle the impact the next one restarts it again.
            self._axes = [_Axis(z, (z - z0) / dt, r, r / dt, 2 * r / (dt * dt)) for z, z0 in ((x, last_x), (y, last_y))]
            return True
        widen = distance2 / self._widen2 if distance2 > self._widen2 else 1.0
        for axis, z, (p, ppp, ppv, pvv, s) in zip(self._axes, (x, y), predicted, strict=True):
            if widen > 1.0:
                ppp, ppv, pvv = ppp * widen, ppv * widen, pvv * widen
                s = ppp + r
            # Update with H = [1, 0].
            kp, kv = ppp / s, ppv / s
            innovation = z - p
            axis.p = p + kp * innovation
            axis.v = axis.v + kv * innovation
            axis.ppp, axis.ppv, axis.pvv = (1 - kp) * ppp, (1 - kp) * ppv, pvv - kv * ppv
        return False

    def state(self) -> tuple[float, float, float, float]:
        assert self._axes is not None
        x, y = self._axes
        return x.p, y.p, x.v, y.v

    def covariances(self) -> tuple[tuple[float, float, float, float], tuple[float, float, float, float]]:
        """Position and velocity covariance blocks, 2x2 row-major (the axes are independent)."""
        assert self._axes is not None
        x, y = self._axes
        return (x.ppp, 0.0, 0.0, y.ppp), (x.pvv, 0.0, 0.0, y.pvv)
