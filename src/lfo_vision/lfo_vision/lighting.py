"""The room's light, measured on the surface and taken out of each image before any colour test.

Colour boxes are written for one light. As the light dims, a fixed box cuts the shaded side of a
ball first (its value falls below the box) and pulls the centroid towards the light, then loses
the ball; a colour cast (daylight's blue, a lamp's warmth) moves hues and saturations out of it.
A wider box is no answer: the marble's red and the walls' brown are a few hues apart.

Instead the light is measured and undone. Reference points are places on the surface (board,
walls, markers: whatever is there) with the colour each showed when the boxes were written
(:func:`choose_reference_points`, run by the set-up). At each calibration refresh the points are
found in the image through the current mapping, and each channel's gain is the median, over the
points, of the colour seen over the reference colour (von Kries' model: the light scales each of
the sensor's channels by its own factor, a brightness change scaling all three alike). The median
over many points, taken again over the points that agree with it, does not mind a marble, a hand or
an arm over some of them, and points too dark to measure or clipped in a channel are left out of
that channel's estimate (a channel clipped nearly everywhere is at least as bright as its clipping
says). Each image window is
then divided by the gains (a lookup table per channel, a few microseconds on a window) and the
colour boxes see the colours they were written for: the whole ball, shaded side and all, in any
light the gains describe. A brightness and a cast are told apart, so this is chromaticity
constancy as well as brightness constancy.

What it cannot do: undo clipping (a channel saturated in a brighter light stays at its
saturated level, divided: the box must allow for it, as it must for the ball's highlight);
bring back detail under the noise in a dark image (0.5x light doubles the noise the boxes see);
or correct light that is not uniform over the surface (a spotlight, a shadow across the board: the
median gives the light of most points, and the boxes must cover the rest). Before any mapping
(the first image, or after the light changed too much for the last gains to find the markers) the
markers are found in :func:`relaxed` boxes, which any light this corrects leaves them in.
"""

from __future__ import annotations

import math
from bisect import bisect_left, bisect_right
from collections.abc import Sequence

import cv2
import numpy as np

from lfo_vision.blobs import ColourRange
from lfo_vision.calibration import SurfaceCalibration
from lfo_vision.lens import Lens

__all__ = ['Illuminant', 'choose_reference_points', 'relaxed']

DARK = 20.0
"""A channel at or below this level is too dark to measure a gain from (noise, quantisation)."""
CLIPPED = 250.0
"""A channel at or above this level may be clipped: its true level is not known."""
PATCH = 1
"""Colours are the mean of the (2 PATCH + 1)^2 pixels around a point, against the noise."""
UNIFORM_PX = 3
"""A reference point's colour is uniform this far around it, so a few pixels' misplacement (a tilt, a lens) keep its colour."""
UNIFORM_LEVELS = 16
"""The most a uniform region's colour varies (the span of each channel, after a 3 x 3 blur of the noise)."""
MIN_POINTS = 5
"""The fewest usable points a channel's gain is measured from."""
AGREE = 0.15
"""Points whose ratio is further than this from the median are covered or shaded, not lit as the rest."""
RESTATE = 0.02
"""Gains within this of 1 are no change of light: the image is used as it is, at no cost."""
RETABLE = 0.002
"""Gains changed by less than this move no level of the lookup table by half a step: it is kept."""
_LEVELS = np.arange(256, dtype=float)[:, None]


def relaxed(colour: ColourRange) -> ColourRange:
    """A box that holds ``colour``'s objects under any light the gains correct, for finding markers before them.

    A dimmer light lowers value only, a cast moves hue a little and saturation more. What else
    falls into the wider box (a dark pixel's noisy hue) must be told apart by shape, as the
    markers are.
    """
    (h0, s0, v0), (h1, s1, _) = colour.low, colour.high
    wraps = h0 > h1
    h0, h1 = h0 - 5, h1 + 5
    if not wraps:
        h0, h1 = max(0, h0), min(180, h1)
    elif h0 <= h1 or h0 < 0 or h1 > 180:  # widened all round the hue circle
        h0, h1 = 0, 180
    return ColourRange(low=(h0, round(0.6 * s0), round(0.3 * v0)), high=(h1, s1, 255))


_OFFSETS = np.arange(-PATCH, PATCH + 1, dtype=np.float32)
_PATCH_GRID = np.stack(np.meshgrid(_OFFSETS, _OFFSETS), axis=-1).reshape(1, -1, 2)


def _patch_colours(bgr: np.ndarray, pixels: np.ndarray) -> np.ndarray:
    """The mean colour (K x 3) of the patch around each of K pixels (K x 2); black where a patch is outside the image.

    A mean, not a median, and in two OpenCV calls, as it runs at every calibration: the points
    are where the colour is uniform, and a point an object covers is an outlier the median over
    the points leaves out.
    """
    grid = (pixels.reshape(-1, 1, 2) + _PATCH_GRID).astype(np.float32, copy=False)
    samples = cv2.remap(bgr, grid, None, cv2.INTER_NEAREST, borderMode=cv2.BORDER_CONSTANT, borderValue=0)
    return cv2.reduce(samples, 1, cv2.REDUCE_AVG, dtype=cv2.CV_32F).reshape(-1, 3)


def _median(ordered: list[float]) -> float:
    return (ordered[(len(ordered) - 1) // 2] + ordered[len(ordered) // 2]) / 2


def _robust_medians(values: np.ndarray, usable: np.ndarray) -> list[tuple[float, int]]:
    """Each column's median over its usable rows, taken again over those within AGREE of it, and how many those were.

    Many points covered (a hand, an arm) pull a median their way; the ones that agree with it
    are the lit surface. One sort, then plain Python on the sorted columns (the agreeing values
    are a slice of each), as this runs at every calibration where each numpy call costs microseconds.
    """
    columns = np.sort(np.where(usable, values, np.inf), axis=0).T.tolist()
    result = []
    for column, count in zip(columns, np.count_nonzero(usable, axis=0).tolist(), strict=True):
        if not count:
            result.append((math.nan, 0))
            continue
        first = _median(column[:count])
        low, high = bisect_left(column, first * (1 - AGREE), 0, count), bisect_right(column, first * (1 + AGREE), 0, count)
        result.append((_median(column[low:high]), high - low) if high > low else (first, 0))
    return result

def _image_points(calibration: SurfaceCalibration, points: np.ndarray, lens: Lens | None) -> np.ndarray:
    """Pixels (N x 2, as the lens forms them) of N surface points (N x 2, m)."""
    mapped = cv2.perspectiveTransform(points.reshape(-1, 1, 2), calibration.homography).reshape(-1, 2)
    return mapped if lens is None else lens.distort_points(mapped)


def choose_reference_points(bgr: np.ndarray, calibration: SurfaceCalibration, *, count: int = 48,
                            avoid: Sequence[tuple[float, float, float]] = (), lens: Lens | None = None,
                            region: Sequence[tuple[float, float]] = ()
                            ) -> tuple[tuple[tuple[float, float], ...], tuple[tuple[float, float, float], ...]]:
    """Up to ``count`` surface points (m) whose colour the light can be measured on, and the colour at each.

    A point must lie where the image is uniform around it (so a few pixels' misplacement keep
    its colour), neither clipped nor dark, on the surface (inside the convex hull of ``region``'s
    surface points when they are given: the markers; else anywhere in view), and away from the
    ``avoid`` discs (u, v, radius in pixels: the tracked objects, which move). The points are spread
    over the surface and over its colours in turn (board, walls, markers), so each channel has
    points that are neither dark nor clipped in a brighter or a dimmer light: a light board clips in
    a bright room, a dark wall drowns in noise in a dim one.
    """
    smooth = cv2.blur(bgr, (3, 3))
    kernel = np.ones((2 * UNIFORM_PX + 1, 2 * UNIFORM_PX + 1), np.uint8)
    high, low = cv2.dilate(smooth, kernel), cv2.erode(smooth, kernel)
    usable = (((high - low).max(axis=2) <= UNIFORM_LEVELS) & (high.max(axis=2) < CLIPPED)
              & (low.max(axis=2) > 3 * DARK)).astype(np.uint8)
    edge = UNIFORM_PX + PATCH + 1
    usable[:edge], usable[-edge:], usable[:, :edge], usable[:, -edge:] = 0, 0, 0, 0
    if region:
        outline = np.zeros_like(usable)
        corners = _image_points(calibration, np.array(region, dtype=float), lens)
        cv2.fillConvexPoly(outline, cv2.convexHull(np.rint(corners).astype(np.int32)), 1)
        usable &= outline
    for u, v, radius in avoid:
        cv2.circle(usable, (round(u), round(v)), round(radius) + UNIFORM_PX + PATCH, 0, -1)
    rows, columns = np.nonzero(usable)
    if len(rows) == 0:
        return (), ()
    pixels = np.column_stack((columns, rows))
    # Colours in coarse classes, each class a share of the points; classes of a few pixels are
    # the blends along edges, not surfaces.
    classes = [pixels[members] for members in _colour_classes(smooth[rows, columns])]
    chosen = _spread(classes, count, spacing=2 * UNIFORM_PX)
    colours = _patch_colours(bgr, chosen.astype(float))
    ideal = chosen.astype(float) if lens is None else lens.undistort_points(chosen.astype(float))
    inverse = np.linalg.inv(calibration.homography)
    surface = cv2.perspectiveTransform(ideal.reshape(-1, 1, 2), inverse).reshape(-1, 2)
    return (tuple((float(x), float(y)) for x, y in surface),
            tuple((float(b), float(g), float(r)) for b, g, r in colours))


def _colour_classes(colours: np.ndarray, *, step: int = 40, least: int = 30) -> list[np.ndarray]:
    """Indices of ``colours`` (N x 3) by coarse colour class, largest class first, classes of fewer than ``least`` left out."""
    keys = (colours // step).astype(np.int32) @ np.array([1, 256 // step + 1, (256 // step + 1) ** 2])
    classes = [np.flatnonzero(keys == key) for key in np.unique(keys)]
    return sorted((c for c in classes if len(c) >= least), key=len, reverse=True)


def _spread(classes: list[np.ndarray], count: int, *, spacing: float) -> np.ndarray:
    """``count`` pixels from the classes in turn, each the farthest from those chosen so far (farthest-point sampling).

    A class runs out when its farthest pixel is within ``spacing`` of a chosen one.
    """
    nearest = [np.full(len(c), np.inf) for c in classes]
    chosen: list[np.ndarray] = []
    active = list(range(len(classes)))
    while len(chosen) < count and active:
        for i in list(active):
            if len(chosen) == count:
                break
            best = int(np.argmax(nearest[i]))
            if nearest[i][best] < spacing:
                active.remove(i)
                continue
            point = classes[i][best]
            chosen.append(point)
            for pixels, distances in zip(classes, nearest, strict=True):
                np.minimum(distances, np.hypot(*(pixels - point).T), out=distances)
    return np.array(chosen, dtype=np.int64).reshape(-1, 2)


class Illuminant:
    """The light's gains from the reference points, and the images' windows divided by them."""

    def __init__(self, reference_points: Sequence[tuple[float, float]], reference_bgr: Sequence[tuple[float, float, float]],
                 *, lens: Lens | None = None) -> None:
        self._points = np.array(reference_points, dtype=np.float32).reshape(-1, 2)  # to float32 pixels, as remap takes them
        self._reference = np.array(reference_bgr, dtype=float).reshape(-1, 3)
        if len(self._points) != len(self._reference):
            raise ValueError(f'{len(self._points)} reference points but {len(self._reference)} reference colours')
        if len(self._points) < MIN_POINTS:
            raise ValueError(f'need at least {MIN_POINTS} reference points to measure the light, got {len(self._points)}')
        self._measurable = (self._reference > DARK) & (self._reference < CLIPPED)
        self._dark = np.where(self._measurable, DARK, np.inf)  # each channel's darkest usable level; none if unmeasurable
        self._lens = lens
        self.gains: tuple[float, float, float] = (1.0, 1.0, 1.0)
        """The light now over the light of the reference colours, per channel (b, g, r)."""
        self.estimated = False
        """Whether the gains were ever measured (before: 1, the light taken for the reference light)."""
        self._lut: np.ndarray | None = None
        self._lut_gains: tuple[float, float, float] | None = None

    @property
    def lut(self) -> np.ndarray | None:
        """The lookup table (256 x 1 x 3) that divides an image by the gains; None while they are 1."""
        return self._lut

    def update(self, bgr: np.ndarray, calibration: SurfaceCalibration) -> bool:
        """Measure the gains in ``bgr`` at the reference points the mapping places; whether they could be.

        A channel without enough usable points keeps its last gain (or, before any, takes the
        others' mean: a light of no colour).
        """
        seen = _patch_colours(bgr, _image_points(calibration, self._points, self._lens))  # out of view: black, unused
        estimates = _robust_medians(seen / self._reference, (seen > self._dark) & (seen < CLIPPED))
        known = [count >= MIN_POINTS for _, count in estimates]
        if not any(known):
            return False
        neutral = sum(gain for (gain, _), k in zip(estimates, known, strict=True) if k) / sum(known)
        fallback = self.gains if self.estimated else (neutral, neutral, neutral)
        gains = [gain if k else last for (gain, _), k, last in zip(estimates, known, fallback, strict=True)]
        if not all(known):
            # A channel clipped at most points is at least as bright as that says (a warm lamp on a
            # light board: red clips everywhere but on the walls).
            floors = _robust_medians(CLIPPED / self._reference, self._measurable & (seen >= CLIPPED))
            gains = [gain if k or not n else max(gain, floor) for gain, k, (floor, n) in zip(gains, known, floors, strict=True)]
        self.gains = (gains[0], gains[1], gains[2])
        self.estimated = True
        if max(abs(g - 1.0) for g in gains) <= RESTATE:
            self._lut = self._lut_gains = None
        elif self._lut_gains is None or max(abs(g / h - 1.0) for g, h in zip(gains, self._lut_gains, strict=True)) > RETABLE:
            self._lut = np.clip(np.rint(_LEVELS / np.array(gains)), 0, 255).astype(np.uint8).reshape(256, 1, 3)
            self._lut_gains = self.gains
        return True

    def normalise(self, bgr: np.ndarray) -> np.ndarray:
        """``bgr`` (an image or a window of one) as it would look in the reference light: a new array, or itself at gains 1."""
        return bgr if self._lut is None else cv2.LUT(bgr, self._lut)
