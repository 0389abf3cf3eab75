"""The humanoid's head camera over the air hockey table, rendered with OpenCV.

The camera's pose comes from the head joints through the humanoid's model (the URDF's
``head_camera_optical`` frame), so the view moves as the head pans and tilts. What is static
for a head pose (the floor, the table's rims, surface, centre line and goals, the six calibration
markers: flat polygons clipped at the camera's near plane and projected, anti-aliased, which costs
a fraction of a texture warp of the whole image) is drawn once per pose and reused while the head
is still.

Over it each frame: the puck and both paddles as cylinders (a darker side, the top face in the
object's colour at its height above the table), nearest last; an object moving during the
exposure is drawn at several instants across it and averaged, which is motion blur with the
static scene left sharp. Then the arm (upper arm, forearm, hand and the paddle's handle, from
the URDF's visual shapes at the frame's joints) as an occluder: a shape's image is the convex
hull of its projected corners or end circles, exact for convex solids. Last the sensor's noise
(:class:`lfo_sim_bridge.camera.Sensor`, as the maze's camera).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Protocol

import cv2
import numpy as np

from lfo_primitives_ros.hockey.humanoid import Humanoid, Shape
from lfo_sim_bridge.camera import Pinhole, Sensor

__all__ = ['ARM_LINKS', 'HeadCamera', 'HeadCameraParams']

ARM_LINKS: tuple[str, ...] = ('r_upper_arm', 'r_forearm', 'r_hand', 'paddle_handle')
"""The links drawn as occluders: the playing arm, as far as the camera can see it over the table."""
_OPTICAL = 'head_camera_optical'
_SHIFT = 4  # cv2 sub-pixel bits
_EDGE = 32  # vertices of a projected circle
_SAME_POSE = 1e-6  # camera moved less than this (m, rad): the cached background still holds (0.0003 px at f 320)
_MAX_INSTANTS = 12  # motion blur: at most this many instants across the exposure
_NEAR = 0.01  # m: the near plane; what is closer to the camera is not drawn


class TableGeometry(Protocol):
    length: float
    width: float
    goal_width: float
    rim_thickness: float
    puck_radius: float
    puck_height: float
    mallet_radius: float
    mallet_height: float


class PuckLike(Protocol):
    x: float
    y: float
    vx: float
    vy: float


class PaddleLike(Protocol):
    x: float
    y: float
    z: float
    vx: float
    vy: float


@dataclass(frozen=True, kw_only=True)
class HeadCameraParams:
    surface_bgr: tuple[int, int, int] = (222, 222, 218)
    line_bgr: tuple[int, int, int] = (175, 175, 175)
    rim_bgr: tuple[int, int, int] = (70, 70, 75)
    goal_bgr: tuple[int, int, int] = (20, 20, 20)
    floor_bgr: tuple[int, int, int] = (40, 38, 36)
    marker_bgr: tuple[int, int, int] = (200, 60, 30)
    marker_radius: float = 0.025
    puck_bgr: tuple[int, int, int] = (0, 215, 235)
    robot_paddle_bgr: tuple[int, int, int] = (30, 30, 210)
    person_paddle_bgr: tuple[int, int, int] = (40, 175, 40)
    side_shade: float = 0.45
    """An object's side is its colour times this: darker than any colour range a tracker uses."""
    arm_bgr: tuple[int, int, int] = (140, 166, 191)
    exposure_s: float = 0.004
    noise_std: float = 2.0
    hidden_markers: tuple[int, ...] = ()
    """Markers covered (by a hand, by glare): not drawn. For testing calibration."""


def _circle(radius: float) -> np.ndarray:
    angles = np.linspace(0.0, 2 * math.pi, _EDGE, endpoint=False)
    return np.column_stack((radius * np.cos(angles), radius * np.sin(angles), np.zeros(_EDGE)))


def _fixed(pixels: np.ndarray) -> np.ndarray:
    return np.round(pixels * (1 << _SHIFT)).astype(np.int32)


class HeadCamera:
    def __init__(self, table: TableGeometry, humanoid: Humanoid, camera: Pinhole, *,
                 markers: Sequence[tuple[float, float]], params: HeadCameraParams = HeadCameraParams(),
                 seed: int = 0) -> None:
        self.table, self.humanoid, self.camera, self.params = table, humanoid, camera, params
        self.markers = np.array([(x, y, 0.0) for x, y in markers], dtype=float).reshape(-1, 3)
        shape = (camera.height_px, camera.width, 3)
        self._frame = np.empty(shape, np.uint8)
        self._background = np.empty(shape, np.uint8)
        self._floor = np.empty(shape, np.uint8)
        self._floor[:] = params.floor_bgr  # once: filling with a colour is slow (4 ms), copying is not
        self._background_pose: tuple[np.ndarray, np.ndarray] | None = None
        self._sensor = Sensor(shape, noise_std=params.noise_std, blur=False, lighting_gain=1.0,
                              rng=np.random.default_rng(seed))
        self._disc = {r: _circle(r) for r in (table.puck_radius, table.mallet_radius, params.marker_radius)}
        self._scenery = self._table_polygons()
        self.backgrounds_drawn = 0

    def _table_polygons(self) -> list[tuple[np.ndarray, tuple[int, int, int]]]:
        """The table's flat parts in drawing order, each a convex polygon on the surface (z = 0)."""
        t, p = self.table, self.params
        lx, wy, m, g = t.length / 2, t.width / 2, t.rim_thickness, t.goal_width / 2

        def box(x0: float, y0: float, x1: float, y1: float) -> np.ndarray:
            return np.array([(x0, y0, 0.0), (x1, y0, 0.0), (x1, y1, 0.0), (x0, y1, 0.0)])

        polygons = [(box(-lx - m, -wy - m, lx + m, wy + m), p.rim_bgr), (box(-lx, -wy, lx, wy), p.surface_bgr),
                    (box(-0.002, -wy, 0.002, wy), p.line_bgr)]
        polygons += [(box(end * lx, -g, end * (lx + m), g), p.goal_bgr) for end in (-1.0, 1.0)]
        polygons += [(self._disc[p.marker_radius] + marker, p.marker_bgr) for i, marker in enumerate(self.markers)
                     if i not in p.hidden_markers]
        return polygons

    def camera_pose(self, joints_q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """World-to-optical rotation and the camera's position in the table frame, for these joints."""
        rotation, position = self.humanoid.frame_poses(joints_q, [_OPTICAL])[_OPTICAL]
        return rotation.T, position

    def project(self, joints_q: np.ndarray, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Pixels and depths of table-frame points, seen from the head at these joints."""
        return self.camera.project_many(*self.camera_pose(joints_q), np.asarray(points, dtype=float).reshape(-1, 3))

    def _draw_background(self, rotation_cw: np.ndarray, position: np.ndarray) -> None:
        np.copyto(self._background, self._floor)
        for polygon, bgr in self._scenery:
            optical = (polygon - position) @ rotation_cw.T
            if optical[:, 2].min() <= _NEAR:
                optical = _clip_near(optical)
                if len(optical) < 3:
                    continue
            self._fill(self._background, self.camera.project_optical(optical), bgr, convex=True)
        self.backgrounds_drawn += 1

    @staticmethod
    def _fill(image: np.ndarray, pixels: np.ndarray, bgr: tuple[int, ...], offset: tuple[int, int] = (0, 0), *,
              convex: bool = False) -> None:
        """Fills the convex hull of the pixels (``convex``: they already are a convex polygon's corners, in order)."""
        if not convex:
            pixels = cv2.convexHull((pixels - offset).astype(np.float32)).reshape(-1, 2)
        elif offset != (0, 0):
            pixels = pixels - offset
        cv2.fillConvexPoly(image, _fixed(pixels), bgr, cv2.LINE_AA, _SHIFT)

    def _draw_cylinder(self, frame: np.ndarray, pose: tuple[np.ndarray, np.ndarray], centre: np.ndarray,
                       velocity: np.ndarray, radius: float, height: float, bgr: tuple[int, int, int]) -> None:
        """An upright cylinder standing at ``centre``, blurred along ``velocity`` over the exposure."""
        disc = self._disc[radius]
        side_bgr = tuple(round(c * self.params.side_shade) for c in bgr)
        top = np.array([0.0, 0.0, height])
        half_path = velocity * self.params.exposure_s / 2
        ends, _ = self.camera.project_many(*pose, np.array([centre - half_path, centre + half_path]))
        instants = max(1, min(_MAX_INSTANTS, math.ceil(float(np.hypot(*(ends[1] - ends[0]))))))
        steps = [0.0] if instants == 1 else [2 * k / (instants - 1) - 1 for k in range(instants)]
        at = np.array([centre + half_path * f for f in steps])
        points = np.concatenate([(disc[None, :, :] + at[:, None, :]), (disc[None, :, :] + at[:, None, :] + top)], axis=1)
        pixels, depth = self.camera.project_many(*pose, points.reshape(-1, 3))
        if depth.min() <= _NEAR:
            return
        pixels = pixels.reshape(instants, 2 * _EDGE, 2)
        if instants == 1:
            self._fill(frame, pixels[0], side_bgr)
            self._fill(frame, pixels[0, _EDGE:], bgr, convex=True)
            return
        # Blur: the window the path covers, drawn at each instant on a copy of the scene behind it, averaged.
        x0, y0 = np.maximum(np.floor(pixels.reshape(-1, 2).min(axis=0)).astype(int) - 2, 0)
        x1, y1 = np.minimum(np.ceil(pixels.reshape(-1, 2).max(axis=0)).astype(int) + 3, (frame.shape[1], frame.shape[0]))
        if x1 <= x0 or y1 <= y0:
            return
        window = frame[y0:y1, x0:x1]
        total = np.zeros(window.shape, np.uint16)
        for instant in pixels:
            scene = window.copy()
            self._fill(scene, instant, side_bgr, (x0, y0))
            self._fill(scene, instant[_EDGE:], bgr, (x0, y0), convex=True)
            total += scene
        window[:] = (total + instants // 2) // instants

    def _draw_arm(self, frame: np.ndarray, pose: tuple[np.ndarray, np.ndarray], shapes: list[Shape]) -> None:
        corners = []
        for shape in shapes:
            hx, hy, hz = shape.half_extents
            if shape.kind == 'box':
                local = _BOX_CORNERS * (hx, hy, hz)
            else:
                circle = self._circle_of(hx)
                axis = np.array([0.0, 0.0, hz])
                local = np.vstack((circle - axis, circle + axis))
            corners.append(local @ shape.rotation.T + shape.translation)
        pixels, depth = self.camera.project_many(*pose, np.vstack(corners))
        start = 0
        for points in corners:
            end = start + len(points)
            if depth[start:end].min() > _NEAR:
                self._fill(frame, pixels[start:end], self.params.arm_bgr)
            start = end

    def _circle_of(self, radius: float) -> np.ndarray:
        circle = self._disc.get(radius)
        if circle is None:
            circle = self._disc[radius] = _circle(radius)
        return circle

    def render(self, joints_q: np.ndarray, puck: PuckLike | None, robot_paddle: PaddleLike | None,
               person_paddle: PaddleLike | None, time_s: float = 0.0) -> np.ndarray:
        """The camera image (bgr8) for the humanoid's joints and the objects' states (None: not on the table).

        The states are the scene at mid-exposure of the frame taken at ``time_s`` (which only names
        the frame: the states carry the motion). The returned array is reused by the next call.
        """
        p, t = self.params, self.table
        pose = self.camera_pose(joints_q)
        cached = self._background_pose
        if (cached is None or np.abs(cached[0] - pose[0]).max() > _SAME_POSE
                or np.abs(cached[1] - pose[1]).max() > _SAME_POSE):
            self._draw_background(*pose)
            self._background_pose = pose
        frame = self._frame
        np.copyto(frame, self._background)
        objects = []
        if puck is not None:
            objects.append((np.array([puck.x, puck.y, 0.0]), np.array([puck.vx, puck.vy, 0.0]), t.puck_radius,
                            t.puck_height, p.puck_bgr))
        for paddle, bgr in ((robot_paddle, p.robot_paddle_bgr), (person_paddle, p.person_paddle_bgr)):
            if paddle is not None:
                objects.append((np.array([paddle.x, paddle.y, paddle.z]), np.array([paddle.vx, paddle.vy, 0.0]),
                                t.mallet_radius, t.mallet_height, bgr))
        rotation_cw, position = pose
        objects.sort(key=lambda o: -float((rotation_cw @ (o[0] - position))[2]))
        for centre, velocity, radius, height, bgr in objects:
            self._draw_cylinder(frame, pose, centre, velocity, radius, height, bgr)
        self._draw_arm(frame, pose, self.humanoid.visuals(joints_q, ARM_LINKS))
        return self._sensor.expose(frame)


_BOX_CORNERS = np.array([(sx, sy, sz) for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)], dtype=float)


def _clip_near(polygon: np.ndarray) -> np.ndarray:
    """The part of a convex polygon (optical frame) in front of the near plane (Sutherland-Hodgman, one plane)."""
    kept = []
    for i, point in enumerate(polygon):
        following = polygon[(i + 1) % len(polygon)]
        inside, next_inside = point[2] > _NEAR, following[2] > _NEAR
        if inside:
            kept.append(point)
        if inside != next_inside:
            f = (_NEAR - point[2]) / (following[2] - point[2])
            kept.append(point + f * (following - point))
    return np.array(kept).reshape(-1, 3)
