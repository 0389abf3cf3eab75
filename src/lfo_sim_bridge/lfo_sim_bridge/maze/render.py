"""Camera images of the maze: board, walls, holes, goal, corner markers and the marble in its colour.

The static board is drawn once into a top-down texture (0.5 mm per pixel) and warped into the
camera image by the board's homography at the current tilt; the marble is drawn over it, centred
where its centre (one radius above the surface) projects, with a sub-pixel anti-aliased disc and a
highlight. The sensor (:class:`lfo_sim_bridge.camera.Sensor`) adds noise, optional blur and a
lighting gain. One frame takes about 1.7 ms on one core.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from lfo_primitives_ros.maze.layout import Layout
from lfo_sim_bridge.camera import CameraModel, Sensor, surface_rotation

__all__ = ['MazeRenderer', 'RenderParams']

_PX_PER_M = 2000.0
_SHIFT = 4  # cv2 sub-pixel bits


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
    hidden_markers: tuple[int, ...] = ()
    """Markers covered (by a hand, by glare): not drawn. For testing calibration."""


class MazeRenderer:
    def __init__(self, layout: Layout, camera: CameraModel, params: RenderParams, rng: np.random.Generator) -> None:
        self.layout = layout
        self.camera = camera
        self.params = params
        self._texture = self._draw_board()
        w, h = layout.width, layout.height
        # Texture pixel (column, row) -> board metres; row 0 is the far (+y) edge.
        self._texture_to_board = np.array([
            [1.0 / _PX_PER_M, 0.0, -w / 2 + 0.5 / _PX_PER_M],
            [0.0, -1.0 / _PX_PER_M, h / 2 - 0.5 / _PX_PER_M],
            [0.0, 0.0, 1.0],
        ])
        shape = (camera.height_px, camera.width, 3)
        self._frame = np.empty(shape, np.uint8)
        self._sensor = Sensor(shape, noise_std=params.noise_std, blur=params.blur, lighting_gain=params.lighting_gain, rng=rng)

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
        for i, (x, y) in enumerate(layout.markers):
            if i in p.hidden_markers:
                continue
            cv2.circle(texture, self._to_texture(x, y), round(p.marker_radius * _PX_PER_M * (1 << _SHIFT)),
                       p.marker_bgr, -1, cv2.LINE_AA, _SHIFT)
        return texture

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
        if marble is not None:
            u, v, radius = self.marble_pixel(tilt, *marble)
            scale = 1 << _SHIFT
            cv2.circle(frame, (round(u * scale), round(v * scale)), round(radius * scale), p.marble_bgr, -1, cv2.LINE_AA, _SHIFT)
            highlight = tuple(min(255, c + 90) for c in p.marble_bgr)
            cv2.circle(frame, (round((u - radius * 0.35) * scale), round((v - radius * 0.35) * scale)),
                       round(radius * 0.25 * scale), highlight, -1, cv2.LINE_AA, _SHIFT)
        return self._sensor.expose(frame)
