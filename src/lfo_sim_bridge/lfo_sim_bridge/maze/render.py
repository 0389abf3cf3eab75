"""Camera images of the maze: board, walls, holes, goal, corner markers and the marble in its colour.

The static board is drawn once into a top-down texture (0.5 mm per pixel) and warped into the
camera image by the board's homography at the current tilt; the marble is drawn over it, centred
where its centre (one radius above the surface) projects, as a shaded sphere: Lambertian from the
room's light (``light_direction``) over an ambient share, a specular highlight, its edge
anti-aliased by the pixels' coverage. A real ball looks so, and a tracker that cuts a fixed colour
box out of it loses the shaded side first as the light dims, which a flat disc would never show.
The sensor (:class:`lfo_sim_bridge.camera.Sensor`) adds the light's brightness and colour cast
(:meth:`MazeRenderer.set_lighting` changes them between frames), noise and optional blur. One
frame takes about 1.7 ms on one core.

The markers are drawn into each frame, as the polygons their discs project to at their height (they
may stand on the board's frame, above the surface), with any finger covering part of one.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field

import cv2
import numpy as np

from lfo_primitives_ros.maze.layout import Layout
from lfo_sim_bridge.camera import CameraModel, Sensor, surface_rotation

__all__ = ['MazeRenderer', 'RenderParams']

_PX_PER_M = 2000.0
_SHIFT = 4  # cv2 sub-pixel bits
_MARKER_RIM = 64  # vertices of a marker's outline
_FINGER_WIDTH = 0.016  # m: wider than a marker, so its end is all that crosses one
_FINGER_LENGTH = 0.05


@dataclass(frozen=True, kw_only=True)
class RenderParams:
    board_bgr: tuple[int, int, int] = (140, 185, 215)
    wall_bgr: tuple[int, int, int] = (45, 75, 115)
    hole_bgr: tuple[int, int, int] = (25, 25, 25)
    goal_bgr: tuple[int, int, int] = (60, 160, 60)
    marker_bgr: tuple[int, int, int] = (200, 60, 30)
    marker_radius: float = 0.004
    marble_bgr: tuple[int, int, int] = (40, 60, 220)
    background_bgr: tuple[int, int, int] = (35, 35, 35)
    noise_std: float = 2.0
    """Sensor noise (grey levels, standard deviation)."""
    blur: bool = False
    lighting_gain: float = 1.0
    colour_gains: tuple[float, float, float] = (1.0, 1.0, 1.0)
    """The light's colour cast: b, g, r multipliers (a blue daylight, a warm lamp)."""
    light_direction: tuple[float, float, float] = (-0.4, 0.4, 1.0)
    """Towards the room's light from the board (world frame, need not be unit): above, over the -x, +y corner."""
    ambient: float = 0.35
    """The share of the marble's colour its side away from the light still shows."""
    specular: float = 0.5
    """The highlight's peak brightness (of white) and its sharpness (Phong exponent)."""
    shininess: float = 40.0
    hidden_markers: tuple[int, ...] = ()
    """Markers covered (by a hand, by glare): not drawn. For testing calibration."""
    marker_height: float = 0.0
    """How far the markers stand above the surface (m): raised on the board's frame, as on a real board."""
    covered_markers: Mapping[int, float] = field(default_factory=dict)
    """Markers partly covered by a finger reaching in from outside the board: the fraction of each one's
    area covered, by marker index. For testing calibration."""
    finger_bgr: tuple[int, int, int] = (150, 180, 225)


def _segment_offset(covered: float) -> float:
    """Where a straight edge crosses a unit disc (signed distance from its centre) to cut off ``covered`` of its area."""
    low, high = -1.0, 1.0  # the area beyond the edge falls from all to nothing as it moves out
    for _ in range(40):
        middle = (low + high) / 2
        beyond = (math.acos(middle) - middle * math.sqrt(1 - middle * middle)) / math.pi
        low, high = (middle, high) if beyond > covered else (low, middle)
    return (low + high) / 2


class MazeRenderer:
    def __init__(self, layout: Layout, camera: CameraModel, params: RenderParams, rng: np.random.Generator) -> None:
        self.layout = layout
        self.camera = camera
        self.params = params
        self._texture = self._draw_board()
        self._markers, self._marker_colours = self._marker_polygons()
        w, h = layout.width, layout.height
        # Texture pixel (column, row) -> board metres; row 0 is the far (+y) edge.
        self._texture_to_board = np.array([
            [1.0 / _PX_PER_M, 0.0, -w / 2 + 0.5 / _PX_PER_M],
            [0.0, -1.0 / _PX_PER_M, h / 2 - 0.5 / _PX_PER_M],
            [0.0, 0.0, 1.0],
        ])
        shape = (camera.height_px, camera.width, 3)
        self._frame = np.empty(shape, np.uint8)
        self._sensor = Sensor(shape, noise_std=params.noise_std, blur=params.blur, lighting_gain=params.lighting_gain,
                              colour_gains=params.colour_gains, rng=rng)
        light = camera.rotation_cw @ np.array(params.light_direction, dtype=float)
        self._light = light / np.linalg.norm(light)  # in the camera's optical frame, as the sphere's normals
        half_way = self._light + np.array([0.0, 0.0, -1.0])  # towards the light and towards the camera
        self._half_way = half_way / np.linalg.norm(half_way)
        self._marble_bgr = np.array(params.marble_bgr, dtype=np.float32)

    def set_lighting(self, gain: float, colour_gains: tuple[float, float, float] = (1.0, 1.0, 1.0)) -> None:
        """The light of the frames rendered from now on (a drift, a lamp switched on), as RenderParams give it."""
        self._sensor.set_lighting(gain, colour_gains)

    def _to_texture(self, x: float, y: float) -> tuple[int, int]:
        w, h = self.layout.width, self.layout.height
        return (round((x + w / 2) * _PX_PER_M * (1 << _SHIFT)), round((h / 2 - y) * _PX_PER_M * (1 << _SHIFT)))

    def _draw_board(self) -> np.ndarray:
        layout, p = self.layout, self.params
        texture = np.empty((round(layout.height * _PX_PER_M), round(layout.width * _PX_PER_M), 3), np.uint8)
        texture[:] = p.board_bgr
        for hole in layout.holes:
            cv2.circle(texture, self._to_texture(hole.x, hole.y), round(hole.radius * _PX_PER_M * (1 << _SHIFT)),
                       p.hole_bgr, -1, cv2.LINE_AA, _SHIFT)
        goal = layout.goal
        cv2.circle(texture, self._to_texture(goal.x, goal.y), round(goal.radius * _PX_PER_M * (1 << _SHIFT)),
                   p.goal_bgr, -1, cv2.LINE_AA, _SHIFT)
        for wall in layout.walls:
            cv2.rectangle(texture, self._to_texture(wall.x_min, wall.y_max), self._to_texture(wall.x_max, wall.y_min),
                          p.wall_bgr, -1, cv2.LINE_8, _SHIFT)
        return texture

    def _marker_polygons(self) -> tuple[np.ndarray, list[tuple[int, int, int]]]:
        """The markers' discs and the fingers over them, as polygons in board metres (x, y, height).

        They are drawn into each frame rather than into the board's texture, as a raised marker's
        image moves against the surface's with the tilt. A finger is a wide strip whose straight end
        crosses its marker where it leaves the fraction asked uncovered; fingers are drawn at the
        markers' height so that the fraction holds in the image too.
        """
        p = self.params
        angles = np.arange(_MARKER_RIM) * 2 * math.pi / _MARKER_RIM
        rim = p.marker_radius * np.column_stack((np.cos(angles), np.sin(angles)))
        polygons, colours = [], []
        for i, (x, y) in enumerate(self.layout.markers):
            if i in p.hidden_markers:
                continue
            centre = np.array([x, y])
            polygons.append(centre + rim)
            colours.append(p.marker_bgr)
            covered = p.covered_markers.get(i, 0.0)
            if not 0.0 <= covered <= 1.0:
                raise ValueError(f'marker {i} covered by {covered}: a fraction of its area is 0 to 1')
            if covered > 0:
                outward = centre / np.linalg.norm(centre)
                across = np.array([-outward[1], outward[0]]) * _FINGER_WIDTH / 2
                tip = centre + outward * p.marker_radius * _segment_offset(covered)
                polygons.append(np.array([tip - across, tip + across, tip + across + _FINGER_LENGTH * outward,
                                          tip - across + _FINGER_LENGTH * outward]))
                colours.append(p.finger_bgr)
        # Padded to one length (a finger's last corner repeated), they all project in one call.
        flat = np.array([np.vstack((polygon, np.repeat(polygon[-1:], _MARKER_RIM - len(polygon), axis=0)))
                         for polygon in polygons]).reshape(-1, _MARKER_RIM, 2)
        return np.concatenate((flat, np.full((*flat.shape[:2], 1), p.marker_height)), axis=2), colours

    def marble_pixel(self, tilt: tuple[float, float], x: float, y: float) -> tuple[float, float, float]:
        """Where the marble's centre appears (u, v) and its radius in pixels."""
        centre = surface_rotation(*tilt) @ np.array([x, y, self.layout.marble_radius])
        u, v, depth = self.camera.project(centre)
        return u, v, self.camera.fx * self.layout.marble_radius / depth

    def render(self, tilt: tuple[float, float], marble: tuple[float, float] | None) -> np.ndarray:
        """The camera image (bgr8) for this board tilt and marble position (None: not visible).

        The returned array is reused by the next call.
        """
        p = self.params
        homography = self.camera.surface_homography(*tilt) @ self._texture_to_board
        frame = cv2.warpPerspective(self._texture, homography, (self.camera.width, self.camera.height_px),
                                    dst=self._frame, flags=cv2.INTER_LINEAR, borderMode=cv2.BORDER_CONSTANT,
                                    borderValue=p.background_bgr)
        rotation = surface_rotation(*tilt)
        pixels, _ = self.camera.project_many(self.camera.rotation_cw, self.camera.position,
                                             self._markers.reshape(-1, 3) @ rotation.T)
        fixed = np.rint(pixels * (1 << _SHIFT)).astype(np.int32).reshape(self._markers.shape[0], _MARKER_RIM, 2)
        for polygon, colour in zip(fixed, self._marker_colours, strict=True):
            cv2.fillConvexPoly(frame, polygon, colour, cv2.LINE_AA, _SHIFT)
        if marble is not None:
            self._draw_marble(frame, *self.marble_pixel(tilt, *marble))
        return self._sensor.expose(frame)

    def _draw_marble(self, frame: np.ndarray, u: float, v: float, radius: float) -> None:
        """The shaded sphere of ``radius`` pixels centred at (u, v), over what is in ``frame``.

        From the camera's 0.45 m a 6 mm sphere's outline is a circle to a hundredth of a pixel, and each
        pixel's normal is the one an orthographic view gives.
        """
        p = self.params
        height, width = frame.shape[:2]
        x0, y0 = max(0, int(u - radius) - 1), max(0, int(v - radius) - 1)
        x1, y1 = min(width, int(u + radius) + 3), min(height, int(v + radius) + 3)
        if x1 <= x0 or y1 <= y0:
            return
        dy, dx = np.mgrid[y0:y1, x0:x1].astype(np.float32)
        dx -= u
        dy -= v
        distance = np.sqrt(dx * dx + dy * dy)
        coverage = np.clip(radius + 0.5 - distance, 0.0, 1.0)[..., None]  # of each pixel by the disc
        scale = 1.0 / np.maximum(distance, radius)  # normals of the rim's pixels from the rim
        nx, ny = dx * scale, dy * scale
        nz = -np.sqrt(np.maximum(0.0, 1.0 - nx * nx - ny * ny))  # facing the camera, which looks along +z
        lx, ly, lz = self._light
        hx, hy, hz = self._half_way
        diffuse = p.ambient + (1.0 - p.ambient) * np.maximum(0.0, nx * lx + ny * ly + nz * lz)
        highlight = p.specular * 255.0 * np.maximum(0.0, nx * hx + ny * hy + nz * hz) ** p.shininess
        colour = diffuse[..., None] * self._marble_bgr + highlight[..., None]
        patch = frame[y0:y1, x0:x1]
        patch[:] = np.clip(patch + coverage * (colour - patch) + 0.5, 0.0, 255.0)  # rounded as cast
