"""A constant-velocity Kalman filter for an object moving on a plane.

With a position measurement and white-noise acceleration, the x and y axes are independent, so
each is a two-state filter in scalars: a few microseconds per update, where numpy's small-matrix
overhead would cost more than the whole tracking step is allowed to.
"""

from __future__ import annotations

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

    def __init__(self, *, acceleration_noise: float, measurement_noise: float, initial_velocity_std: float) -> None:
        self._q = acceleration_noise**2
        self._r = measurement_noise**2
        self._v0 = initial_velocity_std**2
        self._axes: list[_Axis] | None = None

    @property
    def initialised(self) -> bool:
        return self._axes is not None

    def reset(self) -> None:
        self._axes = None

    def predict_position(self, dt: float) -> tuple[float, float]:
        assert self._axes is not None
        return (self._axes[0].p + self._axes[0].v * dt, self._axes[1].p + self._axes[1].v * dt)

    def update(self, x: float, y: float, dt: float) -> None:
        """Advance ``dt`` seconds and fuse a measured position."""
        if self._axes is None:
            self._axes = [_Axis(z, 0.0, self._r, 0.0, self._v0) for z in (x, y)]
            return
        q, r = self._q, self._r
        for axis, z in zip(self._axes, (x, y), strict=True):
            # Predict: F = [[1, dt], [0, 1]], Q for white-noise acceleration.
            p = axis.p + axis.v * dt
            ppp = axis.ppp + 2 * dt * axis.ppv + dt * dt * axis.pvv + q * dt**4 / 4
            ppv = axis.ppv + dt * axis.pvv + q * dt**3 / 2
            pvv = axis.pvv + q * dt * dt
            # Update with H = [1, 0].
            s = ppp + r
            kp, kv = ppp / s, ppv / s
            innovation = z - p
            axis.p = p + kp * innovation
            axis.v = axis.v + kv * innovation
            axis.ppp, axis.ppv, axis.pvv = (1 - kp) * ppp, (1 - kp) * ppv, pvv - kv * ppv

    def state(self) -> tuple[float, float, float, float]:
        assert self._axes is not None
        x, y = self._axes
        return x.p, y.p, x.v, y.v

    def covariances(self) -> tuple[tuple[float, float, float, float], tuple[float, float, float, float]]:
        """Position and velocity covariance blocks, 2x2 row-major (the axes are independent)."""
        assert self._axes is not None
        x, y = self._axes
        return (x.ppp, 0.0, 0.0, y.ppp), (x.pvv, 0.0, 0.0, y.pvv)
