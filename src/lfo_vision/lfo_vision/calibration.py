"""The image-to-surface mapping, from the surface's markers and the camera's intrinsics.

Four or more markers at known surface positions give the homography H from the surface plane to
the image (exactly from four, least squares from more); it changes as the board tilts or the
camera moves, so it is refreshed often, each marker searched for near where it was last seen and,
when one that should be in view is not there, in the whole image. With one marker fewer than four
(a hand, a glare), the surface's pose is solved from three and the intrinsics (P3P), choosing the
solution that agrees with the last homography, unless ``min_markers`` asks for four. With fewer,
or before four have ever been seen, the surface is reported as not found: a mapping is never guessed.

Which blob is which marker: the one nearest where the last mapping puts it; at first sight (or
when the last mapping no longer finds enough of them, after the camera moved unseen) the one
nearest the marker's expected image position (``hints``: where each appears from the camera's
nominal pose, matched up to a shift of the whole pattern; without hints the four markers are
told apart by the image corner their surface corner is in, for a camera looking straight down).

Objects do not lie on the surface: a marble's centre is one radius above it, which seen obliquely
shifts it by up to two millimetres at the board's edge. With the intrinsics K, H = K [r1 r2 t]
up to scale, so the plane at height h above the surface maps by K [r1 r2 t + h r3] (r3 = r1 x r2),
and each object is mapped through the plane at its own centre's height.

Nor is the centroid of a disc's image the image of its centre: seen obliquely, the disc's near
half is drawn larger than its far half, which moves the centroid towards the camera (up to a
pixel and a half for a hockey marker seen from the robot's head, a few millimetres on the table).
Given the discs' radius (``marker_radius`` here, an object's ``disc_radius_m`` in the tracker),
each centroid is corrected by that shift as the current mapping predicts it, and a blob covering
less than ``min_visible`` of the area the disc's image should have is a disc partly hidden (under
an arm, a puck on a marker, the image's edge) whose centroid is biased, so it is not used.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

import cv2
import numpy as np

from lfo_vision.blobs import COARSE_SCALE, MAX_ASPECT, Blob, ColourRange, find_blobs, measure
from lfo_vision.lens import Lens

__all__ = ['SurfaceCalibration', 'SurfaceCalibrator', 'disc_images']

_RIM = 64  # vertices of a projected disc's outline
_CIRCLE = np.array([np.cos(np.arange(_RIM) * 2 * math.pi / _RIM), np.sin(np.arange(_RIM) * 2 * math.pi / _RIM)])
_POLYGON_AREA = _RIM / (2 * math.pi) * math.sin(2 * math.pi / _RIM)  # a regular polygon's area over its circle's


def disc_images(homography: np.ndarray, centres: np.ndarray, radius: float) -> tuple[np.ndarray, np.ndarray]:
    """Centroids (K x 2, px) and areas (K, px^2) of the images of K discs of ``radius`` at ``centres`` (K x 2, m).

    Exact for the polygon of the disc's outline (shoelace formula), whose area is scaled up to the disc's.
    """
    centres = np.asarray(centres, dtype=float).reshape(-1, 2)
    image = (homography[:, :2] @ (radius * _CIRCLE))[:, None, :] + (homography[:, :2] @ centres.T + homography[:, 2:])[:, :, None]
    with np.errstate(divide='ignore', invalid='ignore'):  # a disc behind the camera: NaN, which no check passes
        u, v = image[0] / image[2], image[1] / image[2]
    u_next, v_next = np.roll(u, -1, axis=1), np.roll(v, -1, axis=1)
    cross = u * v_next - u_next * v
    doubled = cross.sum(axis=1)
    with np.errstate(divide='ignore', invalid='ignore'):
        moments = np.column_stack((((u + u_next) * cross).sum(axis=1), ((v + v_next) * cross).sum(axis=1)))
        centroids = moments / (3 * doubled[:, None])
    return centroids, np.abs(doubled) / (2 * _POLYGON_AREA)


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

    def disc_image(self, x: float, y: float, radius: float, *, height: float = 0.0) -> tuple[float, float, float]:
        """Centroid (u, v) and area (px^2) of the image of a flat disc centred at (x, y), ``height`` above the surface."""
        (centroid,), (area,) = disc_images(self.forward_at(height), np.array([[x, y]]), radius)
        return float(centroid[0]), float(centroid[1]), float(area)

    def image_to_surface(self, u: float, v: float, *, height: float = 0.0) -> tuple[float, float]:
        x, y, w = self.inverse_at(height) @ np.array([u, v, 1.0])
        return float(x / w), float(y / w)

    def surface_to_image(self, x: float, y: float, *, height: float = 0.0) -> tuple[float, float]:
        u, v, w = self.forward_at(height) @ np.array([x, y, 1.0])
        return float(u / w), float(v / w)


class SurfaceCalibrator:
    """Finds the markers in each image it is given and keeps the current calibration."""

    def __init__(self, *, markers: Sequence[tuple[float, float]], colour: ColourRange, lens: Lens,
                 min_area: float, max_area: float, search_px: int = 14, min_markers: int = 3,
                 hints: Sequence[tuple[float, float]] | None = None, max_aspect: float = MAX_ASPECT,
                 marker_radius: float = 0.0, min_visible: float = 0.9) -> None:
        if hints is None and len(markers) != 4:
            raise ValueError(f'need 4 markers, one per corner, or the image position of each, got {len(markers)} markers')
        if len(markers) < 4:
            raise ValueError(f'need at least 4 markers, got {len(markers)}')
        if hints is not None and len(hints) != len(markers):
            raise ValueError(f'{len(hints)} marker image positions for {len(markers)} markers')
        if not 3 <= min_markers <= len(markers):
            raise ValueError(f'min_markers must be 3 to {len(markers)}, got {min_markers}')
        self._markers = np.array(markers, dtype=float)
        self._hints = None if hints is None else np.array(hints, dtype=float)
        self._colour = colour
        self._lens = lens
        self._k = lens.matrix
        self._k_inverse = np.linalg.inv(self._k)
        self._min_area, self._max_area, self._max_aspect = min_area, max_area, max_aspect
        self._search = search_px
        self._min_markers = min_markers
        self._radius, self._min_visible = marker_radius, min_visible
        self._full: np.ndarray | None = None
        self._lut: np.ndarray | None = None
        self.calibration: SurfaceCalibration | None = None

    def update(self, bgr: np.ndarray, coarse: Callable[[], np.ndarray], *,
               lut: np.ndarray | None = None) -> SurfaceCalibration | None:
        """Find the markers in ``bgr``; ``coarse`` gives the frame's coarse HSV image if needed.

        ``lut``: the light's correction (:mod:`lfo_vision.lighting`), applied to each window before
        the colour test, as ``coarse`` must have applied it.
        """
        self._lut = lut
        count = len(self._markers)
        found: list[Blob | None] = [None] * count
        missed = True
        if self._full is not None:
            found, missed = self._search_near_last(bgr)
        if missed:
            found = self._search_whole(bgr, coarse(), found)
        points = [(i, b) for i, b in enumerate(found) if b is not None]
        if self._radius > 0 and len(points) >= 4:
            points = self._whole_discs(points)
        if len(points) >= 4:
            surface = self._markers[[i for i, _ in points]].astype(np.float32)
            image = np.array([(b.u, b.v) for _, b in points], dtype=np.float32)
            if len(points) == 4:
                self._full = cv2.getPerspectiveTransform(surface, image)
                self.calibration = SurfaceCalibration(self._full, self._k_inverse, self._k, 4)
            else:
                self.calibration = self._least_squares(surface, image)
        elif len(points) == 3 and self._min_markers <= 3 and self._full is not None:
            corrected = self._from_three([i for i, _ in points], [b for _, b in points])
            self.calibration = SurfaceCalibration(corrected, self._k_inverse, self._k, 3) if corrected is not None else None
        else:
            self.calibration = None
        return self.calibration

    def _whole_discs(self, points: list[tuple[int, Blob]]) -> list[tuple[int, Blob]]:
        """The markers seen whole, their centroids moved to where their centres appear.

        Which markers are partly hidden is judged against the mapping all of them give (an area is
        not much changed by one biased marker), the shift of each centroid against the mapping the
        whole ones give.
        """
        surface, homography = self._fit(points)
        if homography is None:
            return []
        _, areas = disc_images(homography, surface, self._radius)
        points = [(i, b) for (i, b), area in zip(points, areas.tolist(), strict=True) if b.area >= self._min_visible * area]
        if len(points) < 4:
            return points
        surface, homography = self._fit(points)
        if homography is None:
            return []
        centroids, _ = disc_images(homography, surface, self._radius)
        shifts = (centroids - cv2.perspectiveTransform(surface.reshape(-1, 1, 2), homography).reshape(-1, 2)).tolist()
        return [(i, Blob(b.u - du, b.v - dv, b.area)) for (i, b), (du, dv) in zip(points, shifts, strict=True)]

    def _fit(self, points: list[tuple[int, Blob]]) -> tuple[np.ndarray, np.ndarray | None]:
        surface = self._markers[[i for i, _ in points]]
        homography, _ = cv2.findHomography(surface, np.array([(b.u, b.v) for _, b in points]), 0)
        return surface, homography

    def _least_squares(self, surface: np.ndarray, image: np.ndarray) -> SurfaceCalibration | None:
        """The homography from more than four markers, or None if they do not lie on one plane's image.

        A blob taken for the wrong marker, or a marker partly hidden, shows as a marker far from
        where the others put it: it is left out while more than four remain, then no mapping
        rather than a wrong one.
        """
        while len(surface) > 4:
            homography, _ = cv2.findHomography(surface, image, 0)
            if homography is None or abs(np.linalg.det(homography)) < 1e-12:
                return None
            placed = cv2.perspectiveTransform(surface.reshape(-1, 1, 2), homography).reshape(-1, 2)
            errors = np.hypot(*(placed - image).T)
            if float(errors.max()) <= self._search / 4:
                self._full = homography
                return SurfaceCalibration(homography, self._k_inverse, self._k, len(surface))
            # A marker partly hidden (its centroid moved) or mistaken: the others decide without it.
            keep = np.arange(len(surface)) != int(np.argmax(errors))
            surface, image = surface[keep], image[keep]
        return None

    def _from_three(self, index: list[int], blobs: list[Blob]) -> np.ndarray | None:
        """The surface's pose from three markers (P3P), the solution nearest the last full mapping.

        Three points fix the pose up to a few discrete solutions; the one that puts the hidden
        marker closest to where the last full homography had it is the board's.
        """
        assert self._full is not None
        hidden = [i for i in range(len(self._markers)) if i not in index]
        surface = np.array([(*self._markers[i], 0.0) for i in index])
        image = np.array([(b.u, b.v) for b in blobs])
        count, rotations, translations = cv2.solveP3P(surface, image, self._k, None, flags=cv2.SOLVEPNP_P3P)
        expected = cv2.perspectiveTransform(self._markers[hidden].reshape(-1, 1, 2), self._full).reshape(-1, 2)
        best, best_error = None, math.inf
        for rvec, tvec in zip(rotations[:count], translations[:count], strict=False):
            rotation, _ = cv2.Rodrigues(rvec)
            homography = self._k @ np.column_stack((rotation[:, 0], rotation[:, 1], tvec.reshape(3)))
            placed = cv2.perspectiveTransform(self._markers[hidden].reshape(-1, 1, 2), homography).reshape(-1, 2)
            error = float(np.hypot(*(placed - expected).T).max())
            if error < best_error:
                best, best_error = homography / homography[2, 2], error
        return best if best_error < 4 * self._search else None

    def _measure(self, bgr: np.ndarray, u: float, v: float) -> Blob | None:
        return self._lens.undistort(measure(bgr, self._colour, u, v, self._search, min_area=self._min_area,
                                            max_area=self._max_area, max_aspect=self._max_aspect, lut=self._lut))

    def _search_near_last(self, bgr: np.ndarray) -> tuple[list[Blob | None], bool]:
        """Each marker near where the last mapping puts it, and whether one that should be in view was missed."""
        assert self._full is not None
        predicted = cv2.perspectiveTransform(self._markers.reshape(-1, 1, 2), self._full).reshape(-1, 2)
        height, width = bgr.shape[:2]
        found, missed = [], False
        for u, v in predicted:
            du, dv = self._lens.distort(u, v)
            blob = self._measure(bgr, du, dv)
            found.append(blob)
            missed = missed or (blob is None and -self._search < du < width + self._search
                                and -self._search < dv < height + self._search)
        return found, missed

    def _search_whole(self, bgr: np.ndarray, hsv: np.ndarray, found: list[Blob | None]) -> list[Blob | None]:
        """Assign blobs found anywhere to markers: by the last mapping, else (or if that finds too few) as at first sight."""
        blobs = [self._lens.undistort(b) for b in find_blobs(hsv, self._colour, min_area=self._min_area,
                                                              max_area=self._max_area)]
        result = list(found)
        if self._full is not None:
            expected = cv2.perspectiveTransform(self._markers.reshape(-1, 1, 2), self._full).reshape(-1, 2)
            self._assign(bgr, blobs, expected, 4 * self._search, result)
            if sum(b is not None for b in result) >= self._min_markers:
                return result
            result = list(found)
        if self._hints is None:
            # Marker i is the blob in the image corner matching its surface corner (the camera
            # looks down with the image's top towards +y).
            centre = np.array([bgr.shape[1] / 2, bgr.shape[0] / 2])
            span = np.array([bgr.shape[1] / 2, -bgr.shape[0] / 2])
            self._assign(bgr, blobs, centre + np.sign(self._markers) * span, math.inf, result)
            return result
        self._assign(bgr, blobs, self._hints + self._pattern_shift(blobs), 4 * self._search, result)
        return result

    def _pattern_shift(self, blobs: list[Blob]) -> np.ndarray:
        """The shift of the hinted pattern that puts the most markers on blobs (the camera turned since the hints).

        Of shifts that put as many on blobs, the one that puts them closest: markers nearer each other
        than the tolerance would otherwise be matched one place along.
        """
        assert self._hints is not None
        points = np.array([(b.u, b.v) for b in blobs]).reshape(-1, 2)
        best, best_score = np.zeros(2), (0, 0.0)
        for hint in self._hints:
            for point in points:
                shift = point - hint
                nearest = np.linalg.norm((self._hints + shift)[:, None, :] - points[None, :, :], axis=2).min(axis=1)
                near = nearest < 4 * self._search
                score = (int(near.sum()), -float(nearest[near].sum()))
                if score > best_score:
                    best, best_score = shift, score
        return best

    def _assign(self, bgr: np.ndarray, blobs: list[Blob], expected: np.ndarray, within: float,
                result: list[Blob | None]) -> None:
        """Each blob to the marker expected nearest it, if within ``within`` pixels and that marker is not yet found.

        A blob already taken for a marker (found near where it was) is no other marker.
        """
        taken = [(b.u, b.v) for b in result if b is not None]
        for ideal in blobs:
            if any(math.hypot(ideal.u - u, ideal.v - v) < 2 * COARSE_SCALE for u, v in taken):
                continue
            distances = [math.hypot(ideal.u - e[0], ideal.v - e[1]) for e in expected]
            i = int(np.argmin(distances))
            if result[i] is None and distances[i] < within:
                result[i] = self._measure(bgr, *self._lens.distort(ideal.u, ideal.v))
