"""The camera's lens: intrinsics and distortion, between image pixels and ideal pinhole pixels.

Blob centroids are measured in the image as the lens forms it and undistorted before any
geometry, so the surface homography and the tracking live in an ideal pinhole camera; predictions
are distorted back to find the window to search in. With zero distortion (the simulator, a
rectified camera) both directions are the identity and cost nothing.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import replace

import cv2
import numpy as np

from lfo_vision.blobs import Blob

__all__ = ['SUPPORTED_MODELS', 'Lens']

SUPPORTED_MODELS = ('plumb_bob', 'rational_polynomial')


class Lens:
    def __init__(self, camera_matrix: np.ndarray, distortion: Sequence[float] = ()) -> None:
        self.matrix = np.asarray(camera_matrix, dtype=float).reshape(3, 3)
        self._d = np.asarray(distortion, dtype=float) if any(distortion) else None

    def undistort(self, blob: Blob | None) -> Blob | None:
        if blob is None or self._d is None:
            return blob
        [(u, v)] = self.undistort_points(np.array([[blob.u, blob.v]])).tolist()
        return replace(blob, u=u, v=v)

    def distort(self, u: float, v: float) -> tuple[float, float]:
        if self._d is None:
            return u, v
        [(du, dv)] = self.distort_points(np.array([[u, v]])).tolist()
        return du, dv

    def distort_points(self, pixels: np.ndarray) -> np.ndarray:
        """Ideal pinhole pixels (N x 2) to where the lens forms them."""
        if self._d is None:
            return pixels
        rays = np.column_stack((pixels, np.ones(len(pixels)))) @ np.linalg.inv(self.matrix).T
        distorted, _ = cv2.projectPoints(rays.reshape(-1, 1, 3), np.zeros(3), np.zeros(3), self.matrix, self._d)
        return distorted.reshape(-1, 2)

    def undistort_points(self, pixels: np.ndarray) -> np.ndarray:
        """Pixels as the lens forms them (N x 2) to ideal pinhole pixels."""
        if self._d is None:
            return pixels
        return cv2.undistortPoints(pixels.reshape(-1, 1, 2), self.matrix, self._d, P=self.matrix).reshape(-1, 2)
