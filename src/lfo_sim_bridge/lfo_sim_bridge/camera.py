"""A pinhole camera above a tilting surface, shared by every simulated cell.

The world frame is the level surface frame (origin at the surface's centre, z up). The camera
hangs ``height`` metres above the centre, looking down, its image's top towards +y, and is turned
slightly off vertical (``roll_rad``, ``pitch_rad``) as a real mount is. The surface tilts about
its centre: its orientation is ``R_x(tilt_x) R_y(tilt_y)``, the convention of
:mod:`lfo_msgs_py.frames`.

Rendering a surface is one perspective warp of a top-down texture by the homography this module
computes for the current tilt; moving objects are drawn over it where :meth:`CameraModel.project`
puts them. No distortion is modelled, so ``camera_info`` carries zero plumb-bob coefficients.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ['CameraModel', 'surface_rotation']


def _rx(angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def _ry(angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def surface_rotation(tilt_x: float, tilt_y: float) -> np.ndarray:
    """Orientation of the tilted surface in the world frame."""
    return _rx(tilt_x) @ _ry(tilt_y)


@dataclass(frozen=True, kw_only=True)
class CameraModel:
    width: int = 640
    height_px: int = 480
    fx: float = 800.0
    fy: float = 800.0
    cx: float = 319.5
    cy: float = 239.5
    height: float = 0.45
    """Metres from the camera's centre of projection down to the surface's centre."""
    roll_rad: float = 0.012
    pitch_rad: float = -0.008

    @property
    def matrix(self) -> np.ndarray:
        return np.array([[self.fx, 0.0, self.cx], [0.0, self.fy, self.cy], [0.0, 0.0, 1.0]])

    @property
    def rotation_cw(self) -> np.ndarray:
        """World to camera optical frame (x right, y down, z forward along the view)."""
        looking_down = np.array([[1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, -1.0]])
        return (_rx(self.pitch_rad) @ _ry(self.roll_rad)) @ looking_down

    @property
    def position(self) -> np.ndarray:
        return np.array([0.0, 0.0, self.height])

    def project(self, point_world: np.ndarray) -> tuple[float, float, float]:
        """Pixel (u, v) of a world point and its depth along the optical axis (m)."""
        p = self.rotation_cw @ (np.asarray(point_world, dtype=float) - self.position)
        return (self.fx * p[0] / p[2] + self.cx, self.fy * p[1] / p[2] + self.cy, float(p[2]))

    def surface_homography(self, tilt_x: float, tilt_y: float) -> np.ndarray:
        """Maps surface coordinates (x, y, 1) in metres to homogeneous image pixels."""
        rotation = self.rotation_cw @ surface_rotation(tilt_x, tilt_y)
        translation = -self.rotation_cw @ self.position
        return self.matrix @ np.column_stack((rotation[:, 0], rotation[:, 1], translation))
