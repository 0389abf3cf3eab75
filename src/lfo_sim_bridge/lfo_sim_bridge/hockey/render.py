"""The humanoid's head camera over the air hockey table, rendered with OpenCV.

The camera's pose comes from the head joints through the humanoid's model (the URDF's
``head_camera_optical`` frame), so the view moves as the head pans and tilts. What is static
for a head pose (the floor, the table's rims, surface, centre line and goals, the six calibration
markers: flat polygons clipped at the camera's near plane and projected, anti-aliased, which costs
a fraction of a texture warp of the whole image) is drawn straight into each frame while the head
moves, and once into a copy reused while it is still.

Over it each frame: the puck and both paddles as cylinders (a darker side, the top face in the
object's colour at its height above the table), nearest last; an object moving during the
exposure is smeared along its image's path and composited over the scene behind it, which is
motion blur with the static scene left sharp. Then the arm (upper arm, forearm, hand and the
paddle's handle, from the URDF's visual shapes at the frame's joints) as an occluder: a shape's
image is the convex hull of its projected corners or end circles, exact for convex solids. Last
the sensor's noise (:class:`lfo_sim_bridge.camera.Sensor`, as the maze's camera). Each frame
projects all the scenery's vertices in one call and all the arm's in another: per-shape numpy
calls, not pixels, were most of the time.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Protocol

import cv2
import numpy as np

from lfo_primitives_ros.hockey.humanoid import HEAD_JOINTS, Humanoid, Shape
from lfo_sim_bridge.camera import Pinhole, Sensor

__all__ = ['ARM_LINKS', 'HeadCamera', 'HeadCameraParams']

ARM_LINKS: tuple[str, ...] = ('r_upper_arm', 'r_forearm', 'r_hand', 'paddle_handle')
"""The links drawn as occluders: the playing arm, as far as the camera can see it over the table."""
_OPTICAL = 'head_camera_optical'
_SHIFT = 4  # cv2 sub-pixel bits
_EDGE = 32  # vertices of a projected circle
_SAME_POSE = 1e-6  # head joints moved less than this (rad): the background still holds (0.0003 px at f 320)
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
    return np.rint(pixels * (1 << _SHIFT)).astype(np.int32)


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
        # The camera's pose depends on the head's joints only: the scene behind the objects is kept for them.
        self._head = humanoid.index(HEAD_JOINTS)
        self._last_head: list[float] | None = None
        self._cached_head: list[float] | None = None
        self._sensor = Sensor(shape, noise_std=params.noise_std, blur=False, lighting_gain=1.0,
                              rng=np.random.default_rng(seed))
        colour = self._sensor.lowered  # everything is drawn in the colours the sensor's noise then lifts
        self._floor[:] = colour(params.floor_bgr)  # once: filling with a colour is slow (4 ms), copying is not
        self._arm_bgr = colour(params.arm_bgr)
        # Each frame projects every point it needs in one call (per-shape numpy calls, not pixels,
        # were most of the time): the objects' outlines (bottom and top discs about the centre on
        # the table, in the order puck, robot paddle, person paddle), their paths' ends, the arm's
        # shapes' outlines (each padded to the same count so one batched product places them all).
        t = table
        objects = [(t.puck_radius, t.puck_height, params.puck_bgr), (t.mallet_radius, t.mallet_height, params.robot_paddle_bgr),
                   (t.mallet_radius, t.mallet_height, params.person_paddle_bgr)]
        self._object_outlines = np.stack([_cylinder(r, 0.0, h) for r, h, _ in objects])
        self._object_colours = [(colour(bgr), colour(_shaded(bgr, params.side_shade))) for _, _, bgr in objects]
        self._arm_outlines = np.stack([_outline(shape) for shape in humanoid.visuals(humanoid.configuration({}), ARM_LINKS)])
        polygons = self._table_polygons()
        self._scenery = np.vstack([polygon for polygon, _ in polygons])
        ends = np.cumsum([len(polygon) for polygon, _ in polygons]).tolist()
        self._scenery_parts = list(zip([0, *ends[:-1]], ends, strict=True))
        self._scenery_starts = np.array([0, *ends[:-1]])
        # The rim's box is the one polygon not anti-aliased: the surface covers all of it but its outer
        # edge, dark on the dark floor, and anti-aliasing its area would cost more than the markers'.
        self._scenery_colours = [(colour(bgr), cv2.LINE_8 if i == 0 else cv2.LINE_AA) for i, (_, bgr) in enumerate(polygons)]
        self.backgrounds_drawn = 0

    def set_lighting(self, gain: float, colour_gains: tuple[float, float, float] = (1.0, 1.0, 1.0)) -> None:
        """The light of the frames rendered from now on: ``gain`` times nominal, a cast of b, g, r multipliers."""
        self._sensor.set_lighting(gain, colour_gains)

    def _table_polygons(self) -> list[tuple[np.ndarray, tuple[int, int, int]]]:
        """The table's flat parts in drawing order, each a convex polygon on the surface (z = 0)."""
        t, p = self.table, self.params
        lx, wy, m, g = t.length / 2, t.width / 2, t.rim_thickness, t.goal_width / 2

        def box(x0: float, y0: float, x1: float, y1: float) -> np.ndarray:
            return np.array([(x0, y0, 0.0), (x1, y0, 0.0), (x1, y1, 0.0), (x0, y1, 0.0)])

        polygons = [(box(-lx - m, -wy - m, lx + m, wy + m), p.rim_bgr), (box(-lx, -wy, lx, wy), p.surface_bgr),
                    (box(-0.002, -wy, 0.002, wy), p.line_bgr)]
        polygons += [(box(end * lx, -g, end * (lx + m), g), p.goal_bgr) for end in (-1.0, 1.0)]
        marker = _circle(p.marker_radius)
        polygons += [(marker + centre, p.marker_bgr) for i, centre in enumerate(self.markers) if i not in p.hidden_markers]
        return polygons

    def camera_pose(self, joints_q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """World-to-optical rotation and the camera's position in the table frame, for these joints."""
        rotation, position = self.humanoid.frame_poses(joints_q, [_OPTICAL])[_OPTICAL]
        return rotation.T, position

    def project(self, joints_q: np.ndarray, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Pixels and depths of table-frame points, seen from the head at these joints."""
        return self.camera.project_many(*self.camera_pose(joints_q), np.asarray(points, dtype=float).reshape(-1, 3))

    def _draw_background(self, image: np.ndarray, rotation_cw: np.ndarray, position: np.ndarray) -> None:
        np.copyto(image, self._floor)
        optical = (self._scenery - position) @ rotation_cw.T
        with np.errstate(divide='ignore', invalid='ignore'):
            fixed = _fixed(self.camera.project_optical(optical))
        # Each polygon is filled on its own: cv2.fillPoly of several, even of one colour, is slower.
        nearest = np.minimum.reduceat(optical[:, 2], self._scenery_starts).tolist()
        for (start, end), near, (bgr, line) in zip(self._scenery_parts, nearest, self._scenery_colours, strict=True):
            if near > _NEAR:
                cv2.fillConvexPoly(image, fixed[start:end], bgr, line, _SHIFT)
                continue
            clipped = _clip_near(optical[start:end])
            if len(clipped) >= 3:
                cv2.fillConvexPoly(image, _fixed(self.camera.project_optical(clipped)), bgr, line, _SHIFT)
        self.backgrounds_drawn += 1

    def render(self, joints_q: np.ndarray, puck: PuckLike | None, robot_paddle: PaddleLike | None,
               person_paddle: PaddleLike | None, time_s: float = 0.0) -> np.ndarray:
        """The camera image (bgr8) for the humanoid's joints and the objects' states (None: not on the table).

        The states are the scene at mid-exposure of the frame taken at ``time_s`` (which only names
        the frame: the states carry the motion). The returned array is reused by the next call.
        """
        shapes, frames = self.humanoid.visual_placements(joints_q, ARM_LINKS, (_OPTICAL,))
        rotation, position = frames[_OPTICAL]
        rotation_cw = rotation.T
        frame = self._frame
        head = joints_q[self._head].tolist()
        last, self._last_head = self._last_head, head
        if last is None or max(abs(a - b) for a, b in zip(head, last, strict=True)) > _SAME_POSE:
            # Moving: the scene is drawn straight into the frame (a copy less); once the head stops
            # it is drawn once more, into the cache that the following frames copy.
            self._draw_background(frame, rotation_cw, position)
            self._cached_head = None
        else:
            if self._cached_head != head:
                self._draw_background(self._background, rotation_cw, position)
                self._cached_head = head
            np.copyto(frame, self._background)
        states = (puck, robot_paddle, person_paddle)
        half = self.params.exposure_s / 2
        centres = np.array([(0.0, 0.0, 0.0) if s is None else (s.x, s.y, getattr(s, 'z', 0.0)) for s in states])
        half_paths = np.array([(0.0, 0.0, 0.0) if s is None else (s.vx * half, s.vy * half, 0.0) for s in states])
        rotations, translations = zip(*shapes, strict=True)
        arm = self._arm_outlines @ np.array(rotations).transpose(0, 2, 1) + np.array(translations)[:, None, :]
        world = np.concatenate(((self._object_outlines + centres[:, None, :]).reshape(-1, 3), centres - half_paths,
                                centres + half_paths, arm.reshape(-1, 3)))
        optical = (world - position) @ rotation_cw.T
        depth = optical[:, 2].copy()
        # What is nearer than the near plane is not drawn; kept off zero depth, it projects without overflow.
        np.maximum(optical[:, 2], _NEAR / 2, out=optical[:, 2])
        pixels = self.camera.project_optical(optical)
        fixed = _fixed(pixels)
        outline, objects = 2 * _EDGE, len(states)
        arm_at = objects * (outline + 2)
        nearest_object = depth[:objects * outline].reshape(objects, outline).min(axis=1).tolist()
        nearest_arm = depth[arm_at:].reshape(-1, outline).min(axis=1).tolist()
        ends = pixels[objects * outline:arm_at].tolist()
        path_depth = depth[objects * outline:arm_at].tolist()
        # Farthest first, by the depth of each centre (the mean of its path's ends').
        order = sorted((i for i, s in enumerate(states) if s is not None and nearest_object[i] > _NEAR),
                       key=lambda i: -(path_depth[i] + path_depth[objects + i]))
        for i in order:
            bgr, side_bgr = self._object_colours[i]
            points = fixed[i * outline:(i + 1) * outline]
            side, top = cv2.convexHull(points), points[_EDGE:]
            (u0, v0), (u1, v1) = ends[i], ends[objects + i]
            if math.hypot(u1 - u0, v1 - v0) <= 1.0:  # under a pixel during the exposure: sharp
                cv2.fillConvexPoly(frame, side, side_bgr, cv2.LINE_AA, _SHIFT)
                cv2.fillConvexPoly(frame, top, bgr, cv2.LINE_AA, _SHIFT)
            else:
                _blurred(frame, side, top, (u1 - u0, v1 - v0), side_bgr, bgr)
        for i, nearest in enumerate(nearest_arm):
            if nearest > _NEAR:
                part = fixed[arm_at + i * outline:arm_at + (i + 1) * outline]
                cv2.fillConvexPoly(frame, cv2.convexHull(part), self._arm_bgr, cv2.LINE_AA, _SHIFT)
        return self._sensor.expose(frame, lowered=True)


def _shaded(bgr: tuple[int, int, int], shade: float) -> tuple[int, int, int]:
    b, g, r = (round(c * shade) for c in bgr)
    return b, g, r


def _outline(shape: Shape) -> np.ndarray:
    """2 _EDGE points of an arm shape, in its own frame, whose image's convex hull is the shape's image."""
    hx, hy, hz = shape.half_extents
    if shape.kind == 'box':
        return np.resize(_BOX_CORNERS * (hx, hy, hz), (2 * _EDGE, 3))  # the corners repeated
    return _cylinder(hx, -hz, hz)


def _cylinder(radius: float, bottom: float, top: float) -> np.ndarray:
    """The end circles of an upright cylinder, bottom then top."""
    circle = _circle(radius)
    return np.vstack((circle + np.array([0.0, 0.0, bottom]), circle + np.array([0.0, 0.0, top])))


def _blurred(frame: np.ndarray, side: np.ndarray, top: np.ndarray, path: tuple[float, float], side_bgr: tuple[int, ...],
             bgr: tuple[int, ...]) -> None:
    """Draws a cylinder's image (side hull and top face in fixed point, at mid-exposure) smeared along ``path`` (px).

    Over a 4 ms exposure the object's image only translates, so the time average of the scene is
    the sharp object averaged along the path (its colour premultiplied by its coverage, the
    coverage as a fourth channel) composited over the scene by one minus that coverage. The
    object is drawn turned so that the path is horizontal, averaged along rows (a one-dimensional
    box filter, its ends fractional) and turned back into place: a constant handful of small
    OpenCV calls whatever the speed, where drawing it at a dozen instants took a copy of the scene
    each (and a 2-D filter along the path switches to a DFT beyond 7 x 7 pixels).
    """
    length = math.hypot(*path)
    cos, sin = path[0] / length, path[1] / length
    turn = np.array([[cos, -sin], [sin, cos]])  # row vectors times this: the path along +x
    turned = np.concatenate((side.reshape(-1, 2), top)) @ turn  # fixed point, about the image's origin
    (left, upper), (right, lower) = turned.min(axis=0).tolist(), turned.max(axis=0).tolist()
    one, reach = 1 << _SHIFT, math.ceil(length / 2) + 2
    x0, y0 = math.floor(left / one) - reach, math.floor(upper / one) - 2  # the canvas's origin, turned pixels
    width, height = math.ceil(right / one) + reach + 1 - x0, math.ceil(lower / one) + 3 - y0
    fixed = np.rint(turned - (x0 * one, y0 * one)).astype(np.int32)
    canvas = np.zeros((height, width, 4), np.uint8)
    cv2.fillConvexPoly(canvas, fixed[:len(side)], (*side_bgr, 255), cv2.LINE_AA, _SHIFT)
    cv2.fillConvexPoly(canvas, fixed[len(side):], (*bgr, 255), cv2.LINE_AA, _SHIFT)
    half = length / 2
    box = np.array([max(0.0, min(j + 0.5, half) - max(j - 0.5, -half)) / length for j in range(-reach, reach + 1)],
                   np.float32)
    cv2.sepFilter2D(canvas, -1, box, _ONE, dst=canvas, borderType=cv2.BORDER_CONSTANT)
    # Where the canvas lands in the image: its corners turned back, clipped to the frame.
    xs, ys = [], []
    for cx, cy in ((x0, y0), (x0 + width, y0), (x0, y0 + height), (x0 + width, y0 + height)):
        xs.append(cx * cos - cy * sin)
        ys.append(cx * sin + cy * cos)
    u0, v0 = max(math.floor(min(xs)), 0), max(math.floor(min(ys)), 0)
    u1, v1 = min(math.ceil(max(xs)) + 1, frame.shape[1]), min(math.ceil(max(ys)) + 1, frame.shape[0])
    if u1 <= u0 or v1 <= v0:
        return
    # Image pixel (u, v) is canvas pixel (u, v) @ turn - (x0, y0).
    to_canvas = np.array([[cos, sin, u0 * cos + v0 * sin - x0], [-sin, cos, -u0 * sin + v0 * cos - y0]])
    placed = cv2.warpAffine(canvas, to_canvas, (u1 - u0, v1 - v0), flags=cv2.INTER_LINEAR | cv2.WARP_INVERSE_MAP,
                            borderMode=cv2.BORDER_CONSTANT)
    window = frame[v0:v1, u0:u1]
    cv2.multiply(window, cv2.cvtColor(cv2.bitwise_not(placed[:, :, 3]), cv2.COLOR_GRAY2BGR), dst=window, scale=1.0 / 255)
    cv2.add(window, cv2.cvtColor(placed, cv2.COLOR_BGRA2BGR), dst=window)


_ONE = np.ones(1, np.float32)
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
