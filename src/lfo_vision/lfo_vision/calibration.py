"""The image-to-surface mapping, from the surface's corner markers and the camera's intrinsics.

Four markers at known surface positions give the homography H from the surface plane to the
image; it changes as the board tilts, so it is refreshed often, each marker searched for near
where it was last seen. With one marker hidden (a hand, a glare), the surface's pose is solved
from the three visible ones and the intrinsics (P3P), choosing the solution that agrees with the
last full homography. With fewer, or before four have ever been seen, the surface is reported as
not found: a mapping is never guessed.

Objects do not lie on the surface: a marble's centre is one radius above it, which seen obliquely
shifts it by up to two millimetres at the board's edge. With the intrinsics K, H = K [r1 r2 t]
up to scale, so the plane at height h above the surface maps by K [r1 r2 t + h r3] (r3 = r1 x r2),
and each object is mapped through the plane at its own centre's height.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

import cv2
import numpy as np

from lfo_vision.blobs import Blob, ColourRange, find_blobs, measure
from lfo_vision.lens import Lens

__all__ = ['SurfaceCalibration', 'SurfaceCalibrator']


class SurfaceCalibration:
    """Maps image pixels to surface metres for points at a given height above the surface."""

    def __init__(self, homography: np.ndarray, camera_inverse: np.ndarray, camera_matrix: np.ndarray,
                 markers_seen: int) -> None:
        self.homography = homography
        self.markers_seen = markers_seen
        # K^-1 H = s [r1 r2 t]; scalar arithmetic, as this runs for every image.
        (a1, b1, _), (a2, b2, _), (a3, b3, t3) = (camera_inverse @ homography).tolist()
        scale = 2.0 / (math.sqrt(a1 * a1 + a2 * a2 + a3 * a3) + math.sqrt(b1 * b1 + b2 * b2 + b3 * b3))
        if t3 * scale < 0:  # the surface must be in front of the camera
            scale = -scale
        normal = np.array([a2 * b3 - a3 * b2, a3 * b1 - a1 * b3, a1 * b2 - a2 * b1]) * scale
        self._normal = camera_matrix @ normal
        self._forward: dict[float, np.ndarray] = {0.0: homography}
        self._inverse: dict[float, np.ndarray] = {}

    def forward_at(self, height: float) -> np.ndarray:
        """Surface metres (x, y, 1) at ``height`` above the surface to homogeneous pixels."""
        mapping = self._forward.get(height)
        if mapping is None:
            mapping = self.homography.copy()
            mapping[:, 2] += height * self._normal
            self._forward[height] = mapping
        return mapping

    def inverse_at(self, height: float) -> np.ndarray:
        """Pixels to surface metres for points ``height`` above the surface."""
        mapping = self._inverse.get(height)
        if mapping is None:
            mapping = self._inverse[height] = np.linalg.inv(self.forward_at(height))
        return mapping

    def image_to_surface(self, u: float, v: float, *, height: float = 0.0) -> tuple[float, float]:
        x, y, w = self.inverse_at(height) @ np.array([u, v, 1.0])
        return float(x / w), float(y / w)

    def surface_to_image(self, x: float, y: float, *, height: float = 0.0) -> tuple[float, float]:
        u, v, w = self.forward_at(height) @ np.array([x, y, 1.0])
        return float(u / w), float(v / w)


class SurfaceCalibrator:
    """Finds the markers in each image it is given and keeps the current calibration."""

    def __init__(self, *, markers: Sequence[tuple[float, float]], colour: ColourRange, lens: Lens,
                 min_area: float, max_area: float, search_px: int = 14) -> None:
        if len(markers) != 4:
            raise ValueError(f'need 4 markers, one per corner, got {len(markers)}')
        self._markers = np.array(markers, dtype=float)
        self._colour = colour
        self._lens = lens
        self._k = lens.matrix
        self._k_inverse = np.linalg.inv(self._k)
        self._min_area, self._max_area = min_area, max_area
        self._search = search_px
        self._seen: list[Blob | None] = [None] * 4
        self._full: np.ndarray | None = None
        self.calibration: SurfaceCalibration | None = None

    def update(self, bgr: np.ndarray, coarse: Callable[[], np.ndarray]) -> SurfaceCalibration | None:
        """Find the markers in ``bgr``; ``coarse`` gives the frame's coarse HSV image if needed."""
        found = self._search_near_last(bgr) if self._full is not None else [None] * 4
        if sum(b is not None for b in found) < 4:
            found = self._search_whole(bgr, coarse(), found)
        self._seen = found
        points = [(i, b) for i, b in enumerate(found) if b is not None]
        if len(points) == 4:
            image = np.array([(b.u, b.v) for _, b in points])
            self._full = cv2.getPerspectiveTransform(self._markers.astype(np.float32), image.astype(np.float32))
            self.calibration = SurfaceCalibration(self._full, self._k_inverse, self._k, 4)
        elif len(points) == 3 and self._full is not None:
            corrected = self._from_three([i for i, _ in points], [b for _, b in points])
            self.calibration = SurfaceCalibration(corrected, self._k_inverse, self._k, 3) if corrected is not None else None
        else:
            self.calibration = None
        return self.calibration

    def _from_three(self, index: list[int], blobs: list[Blob]) -> np.ndarray | None:
        """The surface's pose from three markers (P3P), the solution nearest the last full mapping.

        Three points fix the pose up to a few discrete solutions; the one that puts the hidden
        marker closest to where the last full homography had it is the board's.
        """
        assert self._full is not None
        hidden = next(i for i in range(4) if i not in index)
        surface = np.array([(*self._markers[i], 0.0) for i in index])
        image = np.array([(b.u, b.v) for b in blobs])
        count, rotations, translations = cv2.solveP3P(surface, image, self._k, None, flags=cv2.SOLVEPNP_P3P)
        expected = cv2.perspectiveTransform(self._markers[hidden].reshape(1, 1, 2), self._full).reshape(2)
        best, best_error = None, math.inf
        for rvec, tvec in zip(rotations[:count], translations[:count], strict=False):
            rotation, _ = cv2.Rodrigues(rvec)
            homography = self._k @ np.column_stack((rotation[:, 0], rotation[:, 1], tvec.reshape(3)))
            u, v, w = homography @ np.array([*self._markers[hidden], 1.0])
            error = math.hypot(u / w - expected[0], v / w - expected[1])
            if error < best_error:
                best, best_error = homography / homography[2, 2], error
        return best if best_error < 4 * self._search else None

    def _search_near_last(self, bgr: np.ndarray) -> list[Blob | None]:
        assert self._full is not None
        predicted = cv2.perspectiveTransform(self._markers.reshape(-1, 1, 2), self._full).reshape(-1, 2)
        return [self._lens.undistort(measure(bgr, self._colour, *self._lens.distort(u, v), self._search,
                                             min_area=self._min_area, max_area=self._max_area))
                for u, v in predicted]

    def _search_whole(self, bgr: np.ndarray, hsv: np.ndarray, found: list[Blob | None]) -> list[Blob | None]:
        """Assign blobs found anywhere to markers: by the last mapping if any, else by corner."""
        blobs = find_blobs(hsv, self._colour, min_area=self._min_area, max_area=self._max_area)
        result = list(found)
        if self._full is not None:
            expected = cv2.perspectiveTransform(self._markers.reshape(-1, 1, 2), self._full).reshape(-1, 2)
        else:
            # First sight: marker i is the blob in the image corner matching its surface corner
            # (the camera looks down with the image's top towards +y).
            centre = np.array([bgr.shape[1] / 2, bgr.shape[0] / 2])
            span = np.array([bgr.shape[1] / 2, -bgr.shape[0] / 2])
            expected = centre + np.sign(self._markers) * span
        for blob in blobs:
            ideal = self._lens.undistort(blob)
            distances = [math.hypot(ideal.u - e[0], ideal.v - e[1]) for e in expected]
            i = int(np.argmin(distances))
            if result[i] is None and (self._full is None or distances[i] < 4 * self._search):
                result[i] = self._lens.undistort(measure(bgr, self._colour, blob.u, blob.v, self._search,
                                                         min_area=self._min_area, max_area=self._max_area))
        return result
