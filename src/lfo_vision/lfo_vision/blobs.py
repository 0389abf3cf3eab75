"""Colour segmentation: where a blob of one colour is in an image, to a fraction of a pixel.

Colours are HSV boxes in OpenCV's scale (hue 0-180, saturation and value 0-255); a box whose low
hue is above its high hue wraps around red. Centroids are the first moments of the colour mask,
which for a disc of ten pixels' radius are accurate to about a tenth of a pixel. A blob whose
area or shape is implausible for the object (a reflection, two objects touching, a sliver at the
image border) is rejected rather than reported. A lookup table (``lut``, 256 x 1 x 3) given to
the searches is applied to the pixels before the colour test: the light's correction
(:mod:`lfo_vision.lighting`), on the window or the coarse image only.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np

__all__ = ['COARSE_SCALE', 'MAX_ASPECT', 'Blob', 'ColourRange', 'coarse_hsv', 'find_blob', 'find_blobs', 'measure', 'roi']


@dataclass(frozen=True, kw_only=True)
class ColourRange:
    low: tuple[int, int, int]
    high: tuple[int, int, int]

    def __post_init__(self) -> None:
        for name, hsv in (('low', self.low), ('high', self.high)):
            if len(hsv) != 3 or not (0 <= hsv[0] <= 180 and 0 <= hsv[1] <= 255 and 0 <= hsv[2] <= 255):
                raise ValueError(f'colour {name} {hsv} is not an OpenCV HSV triple (h 0-180, s and v 0-255)')
        if self.low[1] > self.high[1] or self.low[2] > self.high[2]:
            raise ValueError(f'colour range {self.low}..{self.high} has low saturation or value above high')

    def mask(self, hsv: np.ndarray) -> np.ndarray:
        low, high = self.low, self.high
        if low[0] <= high[0]:
            return cv2.inRange(hsv, low, high)
        upper = cv2.inRange(hsv, low, (180, high[1], high[2]))
        return cv2.bitwise_or(upper, cv2.inRange(hsv, (0, low[1], low[2]), high), dst=upper)


@dataclass(frozen=True, slots=True)
class Blob:
    u: float
    v: float
    area: float


MAX_ASPECT = 1.6
"""A blob longer than this times its width is no disc seen from above (a disc seen obliquely may be allowed more)."""


def measure(bgr: np.ndarray, colour: ColourRange, u: float, v: float, half: int, *, min_area: float,
            max_area: float, max_aspect: float = MAX_ASPECT, lut: np.ndarray | None = None) -> Blob | None:
    """The blob of ``colour`` in the full-resolution window of ``half`` pixels around (u, v)."""
    window = roi(bgr.shape, u, v, half)
    if window is None:
        return None
    x0, y0, x1, y1 = window
    pixels = bgr[y0:y1, x0:x1] if lut is None else cv2.LUT(bgr[y0:y1, x0:x1], lut)
    return find_blob(cv2.cvtColor(pixels, cv2.COLOR_BGR2HSV), colour, min_area=min_area, max_area=max_area,
                     max_aspect=max_aspect, offset=(x0, y0))


def _plausible(area: float, width: int, height: int, min_area: float, max_area: float, max_aspect: float) -> bool:
    """Area in range, no longer than ``max_aspect`` times as wide, and filling its box the way a disc does (pi/4)."""
    if not min_area <= area <= max_area:
        return False
    if max(width, height) > max_aspect * min(width, height):
        return False
    return area >= 0.5 * width * height


def find_blob(hsv: np.ndarray, colour: ColourRange, *, min_area: float, max_area: float, max_aspect: float = MAX_ASPECT,
              offset: tuple[int, int] = (0, 0)) -> Blob | None:
    """The largest plausible blob of ``colour`` in a small window (around a prediction).

    Usually the window holds the one blob and its mask's moments are the answer. When they are not
    plausible, stray pixels of the colour (noise, an edge) are told apart as separate components so
    they do not move the centroid. A blob cut by the window's edge is refused, as its centroid would
    be biased.
    """
    mask = colour.mask(hsv)
    height, width = mask.shape
    x, y, w, h = cv2.boundingRect(mask)
    if w and x > 0 and y > 0 and x + w < width and y + h < height:
        moments = cv2.moments(mask, binaryImage=True)
        area = moments['m00']
        if _plausible(area, w, h, min_area, max_area, max_aspect):
            return Blob(offset[0] + moments['m10'] / area, offset[1] + moments['m01'] / area, float(area))
    count, _, stats, centroids = cv2.connectedComponentsWithStats(mask, connectivity=8)
    best = None
    for i in range(1, count):
        x, y, w, h, area = stats[i]
        if x == 0 or y == 0 or x + w == width or y + h == height:
            continue
        if _plausible(area, w, h, min_area, max_area, max_aspect) and (best is None or area > stats[best][4]):
            best = i
    if best is None:
        return None
    u, v = centroids[best]
    return Blob(offset[0] + float(u), offset[1] + float(v), float(stats[best][4]))


COARSE_SCALE = 4
"""Whole-image searches run at a quarter of the resolution, then each find is measured in full."""


def coarse_hsv(bgr: np.ndarray, lut: np.ndarray | None = None) -> np.ndarray:
    """The image at 1/COARSE_SCALE resolution in HSV, for whole-image searches."""
    small = cv2.resize(bgr, (bgr.shape[1] // COARSE_SCALE, bgr.shape[0] // COARSE_SCALE), interpolation=cv2.INTER_NEAREST)
    if lut is not None:
        cv2.LUT(small, lut, dst=small)
    return cv2.cvtColor(small, cv2.COLOR_BGR2HSV)


def find_blobs(hsv: np.ndarray, colour: ColourRange, *, min_area: float, max_area: float) -> list[Blob]:
    """Candidate blobs of ``colour`` in a coarse image, at full-resolution coordinates.

    At this resolution a marble is a few pixels wide, so only the area is checked here; the
    shape is checked when each candidate is measured in full (:func:`find_blob`).
    """
    count, _, stats, centroids = cv2.connectedComponentsWithStats(colour.mask(hsv), connectivity=8)
    s, s2 = COARSE_SCALE, COARSE_SCALE * COARSE_SCALE
    return [Blob((centroids[i][0] + 0.5) * s - 0.5, (centroids[i][1] + 0.5) * s - 0.5, float(stats[i][4] * s2))
            for i in range(1, count) if min_area * 0.3 <= stats[i][4] * s2 <= max_area * 2]


def roi(shape: tuple[int, ...], u: float, v: float, half: int) -> tuple[int, int, int, int] | None:
    """A window of ``2 * half`` pixels around (u, v) clipped to the image, or None if outside it."""
    if not (math.isfinite(u) and math.isfinite(v)):
        return None
    x0, y0 = max(0, int(u) - half), max(0, int(v) - half)
    x1, y1 = min(shape[1], int(u) + half), min(shape[0], int(v) + half)
    if x1 - x0 < 4 or y1 - y0 < 4:
        return None
    return x0, y0, x1, y1
