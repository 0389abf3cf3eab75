"""Simulated cameras shared by every cell: the pinhole projection, plane homographies and the sensor.

A :class:`Pinhole` is a camera's intrinsics; a pose (``rotation_cw``: world to optical frame, x
right, y down, z forward; ``position``: the centre of projection in the world) places it. Flat
scenery is rendered as one perspective warp of a top-down texture by the homography
:meth:`Pinhole.plane_homography` gives for the plane's pose; moving objects are drawn over it
where :meth:`Pinhole.project` puts them. No distortion is modelled, so ``camera_info`` carries
zero plumb-bob coefficients. :class:`Sensor` then adds the scene's lighting (a brightness and a
colour cast, which may change between frames) and what the sensor does to every frame (noise,
optional blur), the same way for every cell.

:class:`CameraModel` is the maze's overhead camera: it hangs ``height`` metres above the level
surface's centre, looking down, its image's top towards +y, turned slightly off vertical
(``roll_rad``, ``pitch_rad``) as a real mount is. The surface tilts about its centre: its
orientation is ``R_x(tilt_x) R_y(tilt_y)``, the convention of :mod:`lfo_msgs_py.frames`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Self

import cv2
import numpy as np

if TYPE_CHECKING:
    from lfo_vision.camera_info import CameraCalibration

__all__ = ['ENCODINGS', 'CameraModel', 'Pinhole', 'Sensor', 'raw_image', 'surface_rotation']

_BAYER_CHANNELS = {'bayer_rggb8': (2, 1, 1, 0)}
"""The bgr channel each photosite of a 2x2 filter block sees: top left, top right, bottom left, bottom right."""

ENCODINGS = ('bgr8', *_BAYER_CHANNELS)
"""What a simulated camera can send: colour pixels, or a Bayer-filtered sensor's raw image."""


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
class Pinhole:
    width: int = 640
    height_px: int = 480
    fx: float = 800.0
    fy: float = 800.0
    cx: float = 319.5
    cy: float = 239.5

    @classmethod
    def from_calibration(cls, calibration: CameraCalibration, **pose: float) -> Self:
        """The camera a calibration file describes (its distortion is not modelled: it must be zero)."""
        k = calibration.k
        return cls(width=calibration.width, height_px=calibration.height, fx=k[0], fy=k[4], cx=k[2], cy=k[5], **pose)

    @property
    def matrix(self) -> np.ndarray:
        return np.array([[self.fx, 0.0, self.cx], [0.0, self.fy, self.cy], [0.0, 0.0, 1.0]])

    def project_from(self, rotation_cw: np.ndarray, position: np.ndarray, point_world: np.ndarray) -> tuple[float, float, float]:
        """Pixel (u, v) of a world point and its depth along the optical axis (m), for a camera at this pose."""
        p = rotation_cw @ (np.asarray(point_world, dtype=float) - position)
        return (self.fx * p[0] / p[2] + self.cx, self.fy * p[1] / p[2] + self.cy, float(p[2]))

    def project_many(self, rotation_cw: np.ndarray, position: np.ndarray,
                     points_world: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Pixels (N x 2) and depths (N) of N world points; points behind the camera have depth <= 0."""
        optical = (np.asarray(points_world, dtype=float) - position) @ rotation_cw.T
        with np.errstate(divide='ignore', invalid='ignore'):
            return self.project_optical(optical), optical[:, 2]

    def project_optical(self, optical: np.ndarray) -> np.ndarray:
        """Pixels (N x 2) of N points given in the optical frame (in front of the camera)."""
        pixels = optical[:, :2] / optical[:, 2:3]
        pixels *= (self.fx, self.fy)
        pixels += (self.cx, self.cy)
        return pixels

    def plane_homography(self, rotation_cw: np.ndarray, position: np.ndarray, plane_rotation: np.ndarray,
                         plane_origin: np.ndarray) -> np.ndarray:
        """Maps plane coordinates (x, y, 1) in metres to homogeneous image pixels.

        The plane's own frame is ``plane_rotation`` and ``plane_origin`` in the world.
        """
        rotation = rotation_cw @ plane_rotation
        translation = rotation_cw @ (plane_origin - position)
        return self.matrix @ np.column_stack((rotation[:, 0], rotation[:, 1], translation))


@dataclass(frozen=True, kw_only=True)
class CameraModel(Pinhole):
    height: float = 0.45
    """Metres from the camera's centre of projection down to the surface's centre."""
    roll_rad: float = 0.012
    pitch_rad: float = -0.008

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
        return self.project_from(self.rotation_cw, self.position, point_world)

    def surface_homography(self, tilt_x: float, tilt_y: float) -> np.ndarray:
        """Maps surface coordinates (x, y, 1) in metres to homogeneous image pixels."""
        return self.plane_homography(self.rotation_cw, self.position, surface_rotation(tilt_x, tilt_y), np.zeros(3))


class Sensor:
    """The scene's light and what the image sensor adds to every rendered frame: noise, optional blur.

    The light is a brightness (``lighting_gain``) and a colour cast (``colour_gains``: b, g, r
    multipliers, a bluish daylight or a warm lamp), applied to the rendered scene before the noise,
    as a dimmer room gives the sensor less signal but not less noise. :meth:`set_lighting` changes
    it between frames (a cloud, a lamp warming up).

    Noise comes from a bank of pre-drawn noise frames (drawing fresh Gaussian noise for 921,600
    values would take longer than the whole frame budget), uniform with the standard deviation
    asked, added and offset with saturating uint8 arithmetic. A renderer that draws its colours
    already lowered by the offset (:meth:`lowered`) saves the pass that subtracts it
    (``expose(frame, lowered=True)``); only channels darker than the offset come out differently
    (their noise is not clipped at black).
    """

    def __init__(self, shape: tuple[int, int, int], *, noise_std: float, blur: bool, lighting_gain: float,
                 rng: np.random.Generator, colour_gains: tuple[float, float, float] = (1.0, 1.0, 1.0)) -> None:
        spread = max(1, round(noise_std * math.sqrt(12)))
        self._noise_offset = spread // 2
        self._noise = [rng.integers(0, spread + 1, shape, dtype=np.uint8) for _ in range(8)] if noise_std > 0 else []
        self._blur = blur
        self._frames = 0
        self._light: dict[bool, np.ndarray | None] = {}
        self.set_lighting(lighting_gain, colour_gains)

    def set_lighting(self, gain: float, colour_gains: tuple[float, float, float] = (1.0, 1.0, 1.0)) -> None:
        """The light of the frames exposed from now on: ``gain`` times nominal, each channel (b, g, r) times its gain."""
        gains = np.array(colour_gains, dtype=float).reshape(3) * gain
        if not (np.all(np.isfinite(gains)) and np.all(gains >= 0)):
            raise ValueError(f'lighting gains must be finite and not negative, got {gain} x {colour_gains}')
        if np.all(gains == 1.0):
            self._light = {False: None, True: None}
            return
        # One 3-channel lookup table per kind of frame; a lowered frame's offset is taken off the
        # light's effect, so it still comes out lowered by the offset the noise then lifts.
        levels = np.arange(256, dtype=float)[:, None]
        offset = self._noise_offset if self._noise else 0
        self._light = {lowered: np.clip(np.rint(gains * (levels + lift) - lift), 0, 255).astype(np.uint8).reshape(256, 1, 3)
                       for lowered, lift in ((False, 0), (True, offset))}

    def lowered(self, bgr: tuple[int, int, int]) -> tuple[int, int, int]:
        """A colour as a renderer draws it for ``expose(frame, lowered=True)``."""
        b, g, r = (max(0, c - self._noise_offset) if self._noise else c for c in bgr)
        return b, g, r

    def expose(self, frame: np.ndarray, *, lowered: bool = False) -> np.ndarray:
        """Applies the light and the sensor's effects to ``frame`` in place (``lowered``: drawn in :meth:`lowered` colours)."""
        light = self._light[lowered]
        if light is not None:
            cv2.LUT(frame, light, dst=frame)
        if self._noise:
            cv2.add(frame, self._noise[self._frames % len(self._noise)], dst=frame)
            if not lowered:
                cv2.subtract(frame, self._noise_offset, dst=frame)
        if self._blur:
            cv2.GaussianBlur(frame, (3, 3), 0, dst=frame)
        self._frames += 1
        return frame


def raw_image(frame: np.ndarray, encoding: str) -> np.ndarray:
    """The frame (HxWx3 bgr8) as the camera sends it in ``encoding``: itself, or each photosite's one channel.

    A Bayer sensor's pixel sees one colour, so its raw image is one byte a pixel (a third of bgr8's)
    and the receiver interpolates the other two; that is how machine-vision cameras are read.
    """
    if encoding == 'bgr8':
        return frame
    channels = _BAYER_CHANNELS[encoding]
    raw = np.empty(frame.shape[:2], np.uint8)
    for (row, column), channel in zip(((0, 0), (0, 1), (1, 0), (1, 1)), channels, strict=True):
        raw[row::2, column::2] = frame[row::2, column::2, channel]
    return raw
