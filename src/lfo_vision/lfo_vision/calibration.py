"""The image-to-surface mapping, from the surface's markers and the camera's intrinsics.

Four or more markers at known surface positions give the homography H from the surface plane to
the image (exactly from four, least squares from more); it changes as the board tilts or the
camera moves, so it is refreshed often, each marker searched for near where it was last seen and,
when one that should be in view is not there, in the whole image. With one marker fewer than four
(a hand, a glare), the surface's pose is solved from three and the intrinsics (P3P), choosing the
solution that agrees with the last homography (or, at first sight, with the four found when one of
them is refused as partly covered), unless ``min_markers`` asks for four. With fewer, or before
four have ever been seen, the surface is reported as not found: a mapping is never guessed.

Markers need not lie on the surface: on a real board they often stand on its frame, raised above
it, and taken for points of the surface plane they would bend its mapping (corner markers raised
10 mm, seen from 0.45 m, each appear 4 mm out, which scales the mapping: 3 to 3.5 mm RMS error on
the simulated maze's marble). Given their heights (``heights``), they are the 3D points they are:
the surface's pose is solved from them and the intrinsics (SQPnP, then H = K [r1 r2 t]), which
costs more than a homography, so markers all on the surface (the usual case, and the hockey
table's, recalibrated every image) keep the homography.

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
each centroid is corrected by that shift as the current mapping predicts it.

A marker partly hidden (a finger resting on it, an arm, a puck, the image's edge) has its centroid
moved towards its visible part, by pixels, and would bend the mapping by millimetres (half a maze
marker under a finger: 1 to 1.6 mm RMS on the marble; a twentieth of it: 0.3 to 0.4 mm), so it is not used.
A blob is a whole marker only if it covers at least ``min_visible`` of the area the marker's disc
projects to, and if it has the shape of the disc's image (an ellipse): the second moments of its
pixels, seen where that ellipse is a circle, may be elongated at most ``max_elongation`` times and
spread within ``max_spread_error`` of the ellipse's. The area alone misses a small cover, as blur
and the threshold change a marker's area by as much (a twentieth covered, the simulated maze's
markers still have more than their disc's area); the elongation does not, as they change a disc's
width the same way in every direction while a cover shortens it across the cover only; the spread
tells a marker merged with something of its colour. The others then make the mapping.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable, Sequence
from typing import NamedTuple

import cv2
import numpy as np

from lfo_vision.blobs import COARSE_SCALE, MAX_ASPECT, Blob, ColourRange, find_blobs, measure
from lfo_vision.lens import Lens

__all__ = ['DiscImage', 'MarkerWatch', 'SurfaceCalibration', 'SurfaceCalibrator']



class DiscImage(NamedTuple):
    """What a flat disc looks like in the image: an ellipse's centroid, area and second moments."""

    u: float
    v: float
    area: float
    """px^2"""
    covariance: tuple[float, float, float]
    """uu, uv, vv (px^2): the spread of the ellipse's points about its centroid."""
    shift: tuple[float, float]
    """The centroid less the image of the disc's centre (px): where perspective moves a disc's centroid."""


_EDGE_VARIANCE = 0.25
"""px^2: a blur of half a pixel, that an image of a disc's edge is spread by (optics, anti-aliasing, the threshold)."""

_NOT_IN_VIEW = DiscImage(math.nan, math.nan, math.nan, (math.nan, math.nan, math.nan), (math.nan, math.nan))
"""A disc whose image is no ellipse (crossing the horizon, behind the camera): no blob fits it."""


def _disc_image(forward: np.ndarray, x: float, y: float, radius: float) -> DiscImage:
    """The image of the disc of ``radius`` centred at (x, y) in the plane ``forward`` maps to the image.

    A circle's image is a conic: with p = P (u, v, 1) for P the inverse of ``forward`` up to scale
    (its adjugate), the disc is (p1 - x p3)^2 + (p2 - y p3)^2 <= r^2 p3^2, a quadratic form in (u, v)
    whose ellipse has its centroid, area and moments in closed form: exact, and in scalar arithmetic
    as this runs for each marker at each calibration (numpy's per-call cost is most of a small array's).
    """
    (a, b, c), (d, e, f), (g, h, i) = forward.tolist()
    p11, p12, p13 = e * i - f * h, c * h - b * i, b * f - c * e
    p21, p22, p23 = f * g - d * i, a * i - c * g, c * d - a * f
    p31, p32, p33 = d * h - e * g, b * g - a * h, a * e - b * d
    g1, g2, g3 = p11 - x * p31, p12 - x * p32, p13 - x * p33
    h1, h2, h3 = p21 - y * p31, p22 - y * p32, p23 - y * p33
    r1, r2, r3 = radius * p31, radius * p32, radius * p33
    # The form [[a11, a12, b1], [a12, a22, b2], [b1, b2, b0]], negative inside the ellipse.
    a11, a12, a22 = g1 * g1 + h1 * h1 - r1 * r1, g1 * g2 + h1 * h2 - r1 * r2, g2 * g2 + h2 * h2 - r2 * r2
    b1, b2, b0 = g1 * g3 + h1 * h3 - r1 * r3, g2 * g3 + h2 * h3 - r2 * r3, g3 * g3 + h3 * h3 - r3 * r3
    det = a11 * a22 - a12 * a12
    if not det > 0 or not a11 > 0:
        return _NOT_IN_VIEW
    u = (a12 * b2 - a22 * b1) / det
    v = (a12 * b1 - a11 * b2) / det
    size = -(b1 * u + b2 * v) - b0  # the ellipse is (q - centre)^T A (q - centre) <= size
    if not size > 0:
        return _NOT_IN_VIEW
    spread = size / (4 * det)  # a uniform ellipse's covariance is size / 4 A^-1
    w = g * x + h * y + i
    return DiscImage(u, v, math.pi * size / math.sqrt(det), (spread * a22, -spread * a12, spread * a11),
                     (u - (a * x + b * y + c) / w, v - (d * x + e * y + f) / w))


class SurfaceCalibration:
    """Maps image pixels to surface metres for points at a given height above the surface."""

    def __init__(self, homography: np.ndarray, camera_inverse: np.ndarray, camera_matrix: np.ndarray,
                 markers_seen: int) -> None:
        self.homography = homography
        self.markers_seen = markers_seen
        self._camera = camera_inverse, camera_matrix
        self._forward: dict[float, np.ndarray] = {0.0: homography}
        self._inverse: dict[float, np.ndarray] = {}

    @functools.cached_property
    def _normal(self) -> np.ndarray:
        """What a metre of height adds to a point's homogeneous image: K r3 at the homography's scale.

        Made when first needed: the mappings markers are only judged by never need it.
        """
        camera_inverse, camera_matrix = self._camera
        # K^-1 H = s [r1 r2 t]; scalar arithmetic, as this runs for every image.
        (a1, b1, _), (a2, b2, _), (a3, b3, t3) = (camera_inverse @ self.homography).tolist()
        scale = 2.0 / (math.sqrt(a1 * a1 + a2 * a2 + a3 * a3) + math.sqrt(b1 * b1 + b2 * b2 + b3 * b3))
        if t3 * scale < 0:  # the surface must be in front of the camera
            scale = -scale
        return camera_matrix @ (np.array([a2 * b3 - a3 * b2, a3 * b1 - a1 * b3, a1 * b2 - a2 * b1]) * scale)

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
        image = self.disc_shape(x, y, radius, height=height)
        return image.u, image.v, image.area

    def disc_shape(self, x: float, y: float, radius: float, *, height: float = 0.0) -> DiscImage:
        """The image of a flat disc centred at (x, y), ``height`` above the surface, with its second moments."""
        return _disc_image(self.forward_at(height), x, y, radius)

    def project(self, points: np.ndarray) -> np.ndarray:
        """Pixels (N x 2) of N points given as surface metres and height above the surface (N x 3)."""
        image = self.homography[:, :2] @ points[:, :2].T + self.homography[:, 2:]
        if points[:, 2].any():
            image += np.outer(self._normal, points[:, 2])
        return (image[:2] / image[2]).T

    def image_to_surface(self, u: float, v: float, *, height: float = 0.0) -> tuple[float, float]:
        x, y, w = self.inverse_at(height) @ np.array([u, v, 1.0])
        return float(x / w), float(y / w)

    def surface_to_image(self, x: float, y: float, *, height: float = 0.0) -> tuple[float, float]:
        u, v, w = self.forward_at(height) @ np.array([x, y, 1.0])
        return float(u / w), float(v / w)

    def carried_on(self, earlier: SurfaceCalibration, fraction: float) -> SurfaceCalibration:
        """This mapping moved on by ``fraction`` of its change since ``earlier``."""
        return _CarriedOn(earlier, self, fraction)


class _CarriedOn(SurfaceCalibration):
    """A mapping moved on linearly, entry by entry, from two others: ``last`` + ``fraction`` (``last`` - ``earlier``).

    Each height's mapping and inverse is the same combination of theirs, already made (two 3x3
    sums, where a mapping of its own costs an inverse and the plane's normal: tens of microseconds
    in numpy, per image). Their homographies all have H[2, 2] = 1, so entries of the same scale
    are combined; over the hundredths of a radian a board turns between two refreshes a mapping's
    entries change linearly but for the square of that angle (parts in ten thousand), which is also
    about how far the moved-on inverse is from the moved-on mapping's inverse.
    """

    def __init__(self, earlier: SurfaceCalibration, last: SurfaceCalibration, fraction: float) -> None:
        # Not the base's: its homography, the surface's own, is made only if asked for (an image's
        # tracking asks for its objects' heights only).
        self.markers_seen = last.markers_seen
        self._camera = last._camera
        self._forward: dict[float, np.ndarray] = {}
        self._inverse: dict[float, np.ndarray] = {}
        self._from = earlier, last, fraction

    @functools.cached_property
    def homography(self) -> np.ndarray:  # type: ignore[override]
        return self.forward_at(0.0)

    def forward_at(self, height: float) -> np.ndarray:
        return self._moved_on(self._forward, 'forward_at', height)

    def inverse_at(self, height: float) -> np.ndarray:
        return self._moved_on(self._inverse, 'inverse_at', height)

    def _moved_on(self, made: dict[float, np.ndarray], which: str, height: float) -> np.ndarray:
        mapping = made.get(height)
        if mapping is None:
            earlier, last, fraction = self._from
            after = getattr(last, which)(height)
            mapping = made[height] = after + fraction * (after - getattr(earlier, which)(height))
        return mapping


class MarkerWatch(NamedTuple):
    """The marker that moved most between two refreshes, watched until the next (:meth:`SurfaceCalibrator.motion_seen`)."""

    marker: int
    start: tuple[float, float]
    """Where the last refresh has the marker's centre (ideal pinhole px)."""
    change: tuple[float, float]
    """How far it moved since the refresh before (px); (0, 0) for a marker watched for a still surface starting to move."""
    disc: DiscImage | None
    """Its disc's image at the last refresh, if its radius is known: what its blob is judged and corrected by."""


MIN_WATCHED_PX = 0.1
"""A change of the mapping that moves no marker this far is not watched: it is the markers' noise, not motion."""


class SurfaceCalibrator:
    """Finds the markers in each image it is given and keeps the current calibration."""

    def __init__(self, *, markers: Sequence[tuple[float, float]], colour: ColourRange, lens: Lens,
                 min_area: float, max_area: float, search_px: int = 14, min_markers: int = 3,
                 hints: Sequence[tuple[float, float]] | None = None, max_aspect: float = MAX_ASPECT,
                 marker_radius: float = 0.0, min_visible: float = 0.9, max_elongation: float = 1.15,
                 max_spread_error: float = 0.25, heights: Sequence[float] = ()) -> None:
        if hints is None and len(markers) != 4:
            raise ValueError(f'need 4 markers, one per corner, or the image position of each, got {len(markers)} markers')
        if len(markers) < 4:
            raise ValueError(f'need at least 4 markers, got {len(markers)}')
        if hints is not None and len(hints) != len(markers):
            raise ValueError(f'{len(hints)} marker image positions for {len(markers)} markers')
        if heights and len(heights) != len(markers):
            raise ValueError(f'{len(heights)} marker heights for {len(markers)} markers')
        if not 3 <= min_markers <= len(markers):
            raise ValueError(f'min_markers must be 3 to {len(markers)}, got {min_markers}')
        self._markers = np.array(markers, dtype=float)
        self._points = np.column_stack((self._markers, np.array(heights or [0.0] * len(markers), dtype=float)))
        self._point_list: list[list[float]] = self._points.tolist()
        self._raised = bool(np.any(self._points[:, 2]))
        self._hints = None if hints is None else np.array(hints, dtype=float)
        self._colour = colour
        self._lens = lens
        self._k = lens.matrix
        self._k_inverse = np.linalg.inv(self._k)
        self._min_area, self._max_area, self._max_aspect = min_area, max_area, max_aspect
        self._search = search_px
        self._min_markers = min_markers
        self._radius, self._min_visible = marker_radius, min_visible
        self._elongation_squared = max_elongation * max_elongation  # the moments are squared spreads
        self._spread_range = (1 - max_spread_error, 1 + max_spread_error)
        self._full: SurfaceCalibration | None = None
        """The last mapping made from four or more markers: where to look for them, what to judge them by."""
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
        reference = self._full
        if self._radius > 0:
            points, reference = self._whole_discs(points, None if missed else self._full)
        if len(points) >= 4:
            self.calibration = self._least_squares(points)
        elif len(points) == 3 and self._min_markers <= 3 and reference is not None:
            self.calibration = self._from_three(points, reference)
        else:
            self.calibration = None
        return self.calibration

    def watch(self, earlier: SurfaceCalibration, last: SurfaceCalibration) -> MarkerWatch | None:
        """The marker to watch after ``last``: the one that moved most since ``earlier``; None if none moved."""
        moves = last.project(self._points) - earlier.project(self._points)
        marker = int(np.argmax(np.einsum('ij,ij->i', moves, moves)))
        du, dv = moves[marker].tolist()
        if du * du + dv * dv < MIN_WATCHED_PX * MIN_WATCHED_PX:
            return None
        x, y, height = self._point_list[marker]
        return MarkerWatch(marker, last.surface_to_image(x, y, height=height), (du, dv),
                           self._disc(last, marker) if self._radius > 0 else None)

    def still(self, last: SurfaceCalibration) -> tuple[MarkerWatch, ...]:
        """Two neighbouring markers to watch after ``last`` for the surface starting to move (:meth:`moved_px`).

        A tilt about an axis through one marker leaves it where it was, and one through two opposite
        corners both of them; it moves the nearest other.
        """
        x0, y0, _ = self._point_list[0]
        nearest = min(range(1, len(self._point_list)),
                      key=lambda i: math.hypot(self._point_list[i][0] - x0, self._point_list[i][1] - y0))
        watches = []
        for marker in (0, nearest):
            x, y, height = self._point_list[marker]
            watches.append(MarkerWatch(marker, last.surface_to_image(x, y, height=height), (0.0, 0.0),
                                       self._disc(last, marker) if self._radius > 0 else None))
        return tuple(watches)

    def moved_px(self, bgr: np.ndarray, watch: MarkerWatch) -> float:
        """How far the watched marker's centre is in ``bgr`` from where the last refresh has it (px); 0 if not seen whole."""
        seen = self._centre(bgr, watch, *watch.start)
        return 0.0 if seen is None else math.hypot(seen[0] - watch.start[0], seen[1] - watch.start[1])

    def _centre(self, bgr: np.ndarray, watch: MarkerWatch, u: float, v: float) -> tuple[float, float] | None:
        """The watched marker's centre in ``bgr``, looked for around (u, v); None if it is not seen whole."""
        blob = self._measure(bgr, *self._lens.distort(u, v))
        if blob is None:
            return None
        if watch.disc is None:
            return blob.u, blob.v
        if not self._is_disc(blob, watch.disc):
            return None
        return blob.u - watch.disc.shift[0], blob.v - watch.disc.shift[1]

    def motion_seen(self, bgr: np.ndarray, watch: MarkerWatch, expected: float) -> tuple[float, float] | None:
        """How many of the watched change the marker has moved on by in ``bgr`` since the last refresh, along it,
        and how far (px) it is off that change's line.

        Looked for where ``expected`` of them puts it; None if it is not seen whole there.
        """
        (u0, v0), (du, dv) = watch.start, watch.change
        seen = self._centre(bgr, watch, u0 + expected * du, v0 + expected * dv)
        if seen is None:
            return None
        su, sv = seen[0] - u0, seen[1] - v0
        squared = du * du + dv * dv
        return (su * du + sv * dv) / squared, abs(su * dv - sv * du) / math.sqrt(squared)

    def _whole_discs(self, points: list[tuple[int, Blob]],
                     tracked: SurfaceCalibration | None) -> tuple[list[tuple[int, Blob]], SurfaceCalibration | None]:
        """The markers seen whole, their centroids moved to where their centres appear, and the mapping they were judged by.

        They are judged against the last mapping while it finds them where it puts them
        (``tracked``: an area or a shape barely changes between two calibrations), else against
        the mapping all of them give (one biased marker changes an area or a spread by a few
        percent, a cover by tens), or the last one if fewer than four are seen; each centroid's
        shift is taken from the same mapping (under two pixels, it is barely changed by any of
        that). At first sight, when one of four is refused, that mapping also tells the
        solutions of the pose from three (P3P) apart.
        """
        judge = tracked or (self._fit(points) if len(points) >= 4 else self._full)
        if judge is None:
            return [], None
        whole = []
        for i, blob in points:
            disc = self._disc(judge, i)
            if self._is_disc(blob, disc):
                whole.append((i, Blob(blob.u - disc.shift[0], blob.v - disc.shift[1], blob.area, blob.covariance)))
        return whole, judge

    def _disc(self, mapping: SurfaceCalibration, marker: int) -> DiscImage:
        x, y, height = self._point_list[marker]
        return mapping.disc_shape(x, y, self._radius, height=height)

    def _is_disc(self, blob: Blob, disc: DiscImage) -> bool:
        """Whether ``blob`` is all of the disc whose image is ``disc``, by its area and its shape.

        The shape is the blob's second moments seen in coordinates where the disc's image (an
        ellipse) is a unit circle: their principal spreads (generalised eigenvalues), of which the
        ratio is its elongation and the mean its spread. The blob's moments are of pixel centres, so
        a pixel's own 1/12 px^2 is added to them, and the ellipse is blurred by ``_EDGE_VARIANCE``:
        a marker a few pixels across, seen obliquely, is an ellipse a pixel or two wide whose
        thresholded image is as wide again. NaN (a disc whose image is no ellipse) fits nothing.
        """
        if not blob.area >= self._min_visible * disc.area or blob.covariance is None:
            return False
        buu, buv, bvv = blob.covariance
        buu, bvv = buu + 1 / 12, bvv + 1 / 12
        euu, euv, evv = disc.covariance
        euu, evv = euu + _EDGE_VARIANCE, evv + _EDGE_VARIANCE
        disc_det = euu * evv - euv * euv
        # det(B - s E) = 0: s^2 det E - s trace(adj(E) B) + det B = 0, for the squared spreads s
        half_trace = (evv * buu - 2 * euv * buv + euu * bvv) / (2 * disc_det)
        product = (buu * bvv - buv * buv) / disc_det
        root = math.sqrt(max(0.0, half_trace * half_trace - product))
        low, high = half_trace - root, half_trace + root
        spread = math.sqrt(math.sqrt(product))
        return high <= self._elongation_squared * low and self._spread_range[0] <= spread <= self._spread_range[1]

    def _fit(self, points: list[tuple[int, Blob]]) -> SurfaceCalibration | None:
        """The mapping that puts these markers where they are seen (exactly from four, least squares from more).

        Markers on the surface give its homography directly; raised ones the surface's pose, and
        from it the homography, as they are not on the surface's plane.
        """
        index = [i for i, _ in points]
        image = np.array([(b.u, b.v) for _, b in points])
        if self._raised:
            ok, rotation, translation = cv2.solvePnP(self._points[index], image, self._k, None, flags=cv2.SOLVEPNP_SQPNP)
            homography = self._pose_homography(rotation, translation) if ok else None
        elif len(points) == 4:
            homography = cv2.getPerspectiveTransform(self._markers[index].astype(np.float32), image.astype(np.float32))
        else:
            homography, _ = cv2.findHomography(self._markers[index], image, 0)
            if homography is not None and abs(np.linalg.det(homography)) < 1e-12:
                return None  # markers on a line, or blobs taken for the wrong ones: no plane's image
        if homography is None:
            return None
        return SurfaceCalibration(homography, self._k_inverse, self._k, len(points))

    def _pose_homography(self, rotation: np.ndarray, translation: np.ndarray) -> np.ndarray:
        """The surface's homography K [r1 r2 t] for its pose (a Rodrigues vector and a translation)."""
        matrix, _ = cv2.Rodrigues(rotation)
        homography = self._k @ np.column_stack((matrix[:, 0], matrix[:, 1], translation.reshape(3)))
        return homography / homography[2, 2]

    def _least_squares(self, points: list[tuple[int, Blob]]) -> SurfaceCalibration | None:
        """The mapping from four markers, or from more if they agree on it; None if they do not.

        A blob taken for the wrong marker, or a marker partly hidden, shows as a marker far from
        where the others put it: it is left out while more than four remain, then no mapping
        rather than a wrong one.
        """
        calibration = self._fit(points) if len(points) == 4 else None
        while len(points) > 4:
            calibration = self._fit(points)
            if calibration is None:
                return None
            image = np.array([(b.u, b.v) for _, b in points])
            errors = np.hypot(*(calibration.project(self._points[[i for i, _ in points]]) - image).T)
            if float(errors.max()) <= self._search / 4:
                break
            # A marker partly hidden (its centroid moved) or mistaken: the others decide without it.
            worst = int(np.argmax(errors))
            points = points[:worst] + points[worst + 1:]
            calibration = None
        if calibration is not None:
            self._full = calibration
        return calibration

    def _from_three(self, points: list[tuple[int, Blob]], reference: SurfaceCalibration) -> SurfaceCalibration | None:
        """The surface's pose from three markers (P3P), the solution nearest the ``reference`` mapping.

        Three points fix the pose up to a few discrete solutions; the one that puts the other
        marker closest to where the reference (the last full mapping) has it is the board's.
        """
        index = [i for i, _ in points]
        hidden = self._points[[i for i in range(len(self._markers)) if i not in index]]
        image = np.array([(b.u, b.v) for _, b in points])
        count, rotations, translations = cv2.solveP3P(self._points[index], image, self._k, None, flags=cv2.SOLVEPNP_P3P)
        expected = reference.project(hidden)
        best, best_error = None, math.inf
        for rotation, translation in zip(rotations[:count], translations[:count], strict=False):
            placed, _ = cv2.projectPoints(hidden, rotation, translation, self._k, None)
            error = float(np.hypot(*(placed.reshape(-1, 2) - expected).T).max())
            if error < best_error:
                best, best_error = self._pose_homography(rotation, translation), error
        if best is None or best_error >= 4 * self._search:
            return None
        return SurfaceCalibration(best, self._k_inverse, self._k, 3)

    def _measure(self, bgr: np.ndarray, u: float, v: float) -> Blob | None:
        return self._lens.undistort(measure(bgr, self._colour, u, v, self._search, min_area=self._min_area,
                                            max_area=self._max_area, max_aspect=self._max_aspect, lut=self._lut))

    def _search_near_last(self, bgr: np.ndarray) -> tuple[list[Blob | None], bool]:
        """Each marker near where the last mapping puts it, and whether one that should be in view was missed."""
        assert self._full is not None
        predicted = self._full.project(self._points).tolist()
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
            expected = self._full.project(self._points)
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
