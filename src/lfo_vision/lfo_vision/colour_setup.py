"""First-run colour set-up: the colour ranges of a cell's markers and objects, measured from its own images.

A person setting up a new cell knows its geometry (where the markers are on the surface, how large
each tracked object is: the cell's vision parameter file) but not which HSV numbers the camera sees
them in under that room's light. This finds them from a few still frames:

- Colours are told apart by hue. The hue histogram of the saturated pixels is split at its valleys
  into intervals, one per colour the scene holds (the board, the walls, the markers, each object).
- The markers' colour is the interval whose blobs fit the markers' layout: the tracker's own
  calibrator (:class:`lfo_vision.calibration.SurfaceCalibrator`) is run with each interval, and the
  one that finds every marker gives the surface mapping. Nothing is assumed about the colour itself.
- With the mapping, each object's size in the image is known wherever it stands (its disc, or a
  ball's outline, projected at its height), so an object is a blob of that size and round, in an
  interval of its own. Of a cylinder (a puck, a paddle) the camera sees the top face and a darker
  side of the same hue: where the blob is larger than the face and its pixels beyond the face's
  area markedly darker, it is cut midway between the face's brightness and the side's. Objects of
  the same size are told apart by where they stand (``at``: surface metres, from the command line
  or the template's ``<name>.setup_at``).
- Each range is read from that colour's pixels over every frame (the frames' noise is in them): its
  hue their percentiles widened by a margin and kept inside its interval, clear of the next colour
  (red wraps: low hue above high); its least saturation midway between theirs and the surface's, so
  that the blob keeps its true area; its least value well under their darkest (a shadow).
- The reference colours of the surface (:func:`lfo_vision.lighting.choose_reference_points`, inside
  the markers' outline, off the objects and markers) are where the tracker measures the light
  against the light of the set-up.

The result is checked as the tracker will use it: every frame must be calibrated from every marker
and every object found in it exactly once (no second blob of its colour that could be taken for
it). What could not be found raises :class:`SetupError` saying what and what to do.

The frames should be of a still scene (a camera that does not move, objects put down where they
stay): masks are made on the median of the frames, so that a pixel of sensor noise does not decide
what belongs to a blob, and the colours are read from every frame at those masks.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import cv2
import numpy as np

from lfo_vision.blobs import MAX_ASPECT, Blob, ColourRange, coarse_hsv, find_blobs, measure
from lfo_vision.calibration import SurfaceCalibration, SurfaceCalibrator
from lfo_vision.config import surface_markers, tracker_params
from lfo_vision.lens import Lens
from lfo_vision.lighting import choose_reference_points
from lfo_vision.tracker import BlobTracker, ObjectSpec, TrackerParams

__all__ = ['FoundObject', 'Setup', 'SetupError', 'set_up_colours']

SATURATED = 60
"""The least saturation of a pixel that takes part in telling colours apart (greys, white and black do not)."""
DARK = 40
"""Pixels darker than this have no reliable hue (sensor noise decides it)."""
_HUE_MARGIN = 4
_SATURATION_MARGIN = 10
_VALUE_SCALE = 0.6
"""A range's least value is this times the darkest of its pixels (a shadow, a dimmer hour of the day)."""
_ABOVE_SURFACE = 40
"""An object's least saturation is at least this above the surface's: the surface next to it is never in its range."""
_SIDE = 0.8
"""A blob's pixels beyond its face's area this much darker than the face are a side (the side_shade of a cylinder)."""
_FRAME_NS = 16_666_667


class SetupError(RuntimeError):
    """What the set-up could not find in the images, and what to do about it."""


@dataclass(frozen=True, kw_only=True)
class FoundObject:
    name: str
    u: float
    v: float
    """Where its blob's centroid is in the image (px, as the lens forms it)."""
    x: float
    y: float
    """Where it stands on the surface (m)."""
    area_px: float
    expected_area_px: float
    """The area its disc (or a ball's outline) projects to there."""
    colour: ColourRange


@dataclass(frozen=True, kw_only=True)
class Setup:
    values: dict[str, Any]
    """The tracker's parameters, flat (``marble.hsv_low``): the template's with the colours found."""
    params: TrackerParams
    calibration: SurfaceCalibration
    marker_colour: ColourRange
    objects: list[FoundObject]
    reference_points: tuple[tuple[float, float], ...]
    reference_bgr: tuple[tuple[float, float, float], ...]
    preview: np.ndarray
    """The median frame with what was found drawn on it (markers, objects, their masks' outlines, reference points)."""


@dataclass(frozen=True)
class _HueInterval:
    low: int
    high: int
    """Inclusive, OpenCV hue units; low > high wraps around red."""

    def contains(self, hue: np.ndarray) -> np.ndarray:
        if self.low <= self.high:
            return (hue >= self.low) & (hue <= self.high)
        return (hue >= self.low) | (hue <= self.high)

    def colour(self) -> ColourRange:
        """Every saturated, not dark, pixel of these hues."""
        return ColourRange(low=(self.low, SATURATED, DARK), high=(self.high, 255, 255))

    def clip(self, low: int, high: int) -> tuple[int, int]:
        """A hue range (low, high: offsets from the interval's start may wrap) kept inside this interval."""
        width = (self.high - self.low) % 180
        start = (low - self.low) % 180
        end = (high - self.low) % 180
        if start > width:
            start = 0
        if end > width or end < start:
            end = width
        return (self.low + start) % 180, (self.low + end) % 180


def set_up_colours(frames: Sequence[np.ndarray], *, template: Mapping[str, Any], lens: Lens,
                   at: Mapping[str, tuple[float, float]] | None = None) -> Setup:
    """The template's parameters with the colours of its markers and objects as these frames show them.

    ``template``: the flat parameters of the cell's vision file (markers, objects and their sizes;
    its colour ranges are ignored). ``at``: where objects stand (surface m), to tell apart objects
    of the same size. Raises SetupError naming what was not found and what to do.
    """
    stack = _frames(frames)
    still = np.median(stack, axis=0).astype(np.uint8) if len(stack) > 1 else stack[0].copy()
    hsv = cv2.cvtColor(still, cv2.COLOR_BGR2HSV)
    hsv_frames = [cv2.cvtColor(frame, cv2.COLOR_BGR2HSV) for frame in stack]
    values = dict(template)
    markers = _surface_points(values)
    positions = {**_template_positions(values), **(at or {})}
    unknown = sorted(set(positions) - set(values.get('objects') or []))
    if unknown:
        raise SetupError(f"a position is given (--at or setup_at) for {', '.join(unknown)}, not tracked by the template "
                         f"(its objects: {', '.join(values.get('objects') or [])})")

    calibration, marker_colour, marker_areas = _find_markers(still, hsv, hsv_frames, values, markers, lens)
    values['marker_hsv_low'], values['marker_hsv_high'] = list(marker_colour.low), list(marker_colour.high)
    values.setdefault('marker_min_area_px', round(0.4 * min(marker_areas), 1))
    values.setdefault('marker_max_area_px', round(2.5 * max(marker_areas), 1))

    objects = _find_objects(hsv, hsv_frames, values, calibration, marker_colour, lens, positions)
    for found in objects:
        values[f'{found.name}.hsv_low'], values[f'{found.name}.hsv_high'] = list(found.colour.low), list(found.colour.high)
        values.setdefault(f'{found.name}.min_area_px', round(0.4 * found.area_px, 1))
        values.setdefault(f'{found.name}.max_area_px', round(2.5 * found.area_px, 1))

    avoid = [(o.u, o.v, 1.5 * math.sqrt(o.area_px / math.pi) + 3) for o in objects]
    avoid += [(u, v, 1.5 * math.sqrt(max(marker_areas) / math.pi) + 3)
              for u, v in (lens.distort(*calibration.surface_to_image(x, y)) for x, y in markers)]
    outline = cv2.convexHull(markers.astype(np.float32)).reshape(-1, 2).tolist()
    points, bgrs = choose_reference_points(still, calibration, avoid=avoid, lens=lens, region=[(x, y) for x, y in outline])
    values['reference_points'] = [round(c, 5) for point in points for c in point]
    values['reference_bgr'] = [round(c, 1) for bgr in bgrs for c in bgr]

    params = tracker_params(values)
    _verify(stack, params, lens)
    preview = _preview(still, params, calibration, objects, points, lens)
    return Setup(values=values, params=params, calibration=calibration, marker_colour=marker_colour, objects=objects,
                 reference_points=points, reference_bgr=bgrs, preview=preview)


def _frames(frames: Sequence[np.ndarray]) -> np.ndarray:
    if len(frames) == 0:
        raise SetupError('no frames to set up from')
    shapes = {frame.shape for frame in frames}
    if len(shapes) != 1:
        raise SetupError(f'the frames differ in size ({sorted(shapes)}): take them from one camera')
    shape = shapes.pop()
    if len(shape) != 3 or shape[2] != 3 or frames[0].dtype != np.uint8:
        raise SetupError(f'expected HxWx3 bgr8 images, got {shape} {frames[0].dtype}')
    return np.stack(frames)


def _surface_points(values: Mapping[str, Any]) -> np.ndarray:
    try:
        flat = surface_markers(values)
    except ValueError as error:
        raise SetupError(f"the template's markers: {error}") from None
    if not values.get('objects'):
        raise SetupError("the template's 'objects' names nothing to track")
    return np.array(flat, dtype=float).reshape(-1, 2)


def _template_positions(values: Mapping[str, Any]) -> dict[str, tuple[float, float]]:
    positions = {}
    for name in values.get('objects') or []:
        at = values.get(f'{name}.setup_at')
        if at is not None:
            if len(at) != 2:
                raise SetupError(f"the template's '{name}.setup_at' must be [x, y] (m), got {at}")
            positions[name] = (float(at[0]), float(at[1]))
    return positions


def _hue_intervals(hsv: np.ndarray, mask: np.ndarray) -> list[_HueInterval]:
    """The hue intervals of the colours in ``mask``'s pixels, split at the histogram's valleys.

    Two peaks whose valley is more than half the smaller one are one colour (its noise, its shading).
    """
    histogram = cv2.calcHist([hsv], [0], mask, [180], [0, 180]).ravel()
    floor = histogram.sum() * 1e-4
    padded = np.concatenate((histogram[-6:], histogram, histogram[:6]))  # hue is circular
    smooth = np.convolve(padded, cv2.getGaussianKernel(13, 1.5).ravel(), mode='same')[6:-6]
    peaks = [i for i in range(180) if smooth[i] > floor and smooth[i] >= smooth[i - 1] and smooth[i] > smooth[(i + 1) % 180]]

    def valley(k: int) -> int:
        """The lowest hue between peak k and the next one round the circle."""
        start, end = peaks[k], peaks[(k + 1) % len(peaks)]
        return min(((start + j) % 180 for j in range((end - start) % 180 + 1)), key=lambda i: smooth[i])

    shallow = True
    while shallow and len(peaks) > 1:
        shallow = False
        for k in range(len(peaks)):
            lower = min(peaks[k], peaks[(k + 1) % len(peaks)], key=lambda i: smooth[i])
            if smooth[valley(k)] > 0.5 * smooth[lower]:
                peaks.remove(lower)
                shallow = True
                break
    if len(peaks) == 1:  # one colour: its interval is where the histogram holds pixels around its peak
        peak = peaks[0]
        below = next(j for j in range(90) if smooth[(peak - j - 1) % 180] <= floor or j == 89)
        above = next(j for j in range(90) if smooth[(peak + j + 1) % 180] <= floor or j == 89)
        return [_HueInterval((peak - below) % 180, (peak + above) % 180)]
    bounds = [valley(k) for k in range(len(peaks))]
    return [_HueInterval((bounds[k - 1] + 1) % 180, bounds[k]) for k in range(len(peaks))]


def _colour_range(pixels: np.ndarray, interval: _HueInterval, *, surface_saturation: int, value_floor: int) -> ColourRange:
    """A range holding ``pixels`` (N x 3 HSV, from every frame) with margins, its hue inside ``interval``.

    The least saturation is midway between the colour's and the surface's (kept under nearly all the
    colour's pixels), so that an edge pixel, half object and half surface, is in the mask as often as
    not: the blob keeps its true area, which the tracker's check of a disc's visible part relies on.
    """
    hue = pixels[:, 0].astype(float)
    offset = (hue - interval.low) % 180
    low_hue, high_hue = np.percentile(offset, [0.5, 99.5])
    low, high = interval.clip(round(interval.low + low_hue - _HUE_MARGIN), round(interval.low + high_hue + _HUE_MARGIN))
    typical, few = np.percentile(pixels[:, 1], [50.0, 2.0])
    midway = min(round((float(typical) + surface_saturation) / 2), round(float(few)) - _SATURATION_MARGIN)
    saturation = max(midway, surface_saturation + _ABOVE_SURFACE // 2, SATURATED)
    value = max(value_floor, round(_VALUE_SCALE * float(np.percentile(pixels[:, 2], 1.0))))
    return ColourRange(low=(int(low), int(min(saturation, 255)), int(min(value, 255))), high=(int(high), 255, 255))


def _pixels(hsv_frames: Sequence[np.ndarray], mask: np.ndarray, offset: tuple[int, int]) -> np.ndarray:
    """HSV of the pixels under ``mask`` (placed at ``offset`` in the image) in every frame, N x 3."""
    x0, y0 = offset
    h, w = mask.shape
    inner = cv2.erode(mask, np.ones((3, 3), np.uint8)) if cv2.countNonZero(mask) > 30 else mask
    where = inner > 0
    return np.concatenate([frame[y0:y0 + h, x0:x0 + w][where] for frame in hsv_frames])


@dataclass(frozen=True, kw_only=True)
class _MarkerSearch:
    """How the markers are looked for while their colour is not known: the template's sizes, else wide ones."""

    markers: np.ndarray
    hints: list[tuple[float, float]] | None
    min_area: float
    max_area: float
    max_aspect: float
    radius: float
    search_px: int

    @classmethod
    def from_template(cls, values: Mapping[str, Any], markers: np.ndarray, shape: tuple[int, ...]) -> _MarkerSearch:
        hints = values.get('marker_pixels') or None
        return cls(markers=markers, hints=None if hints is None else [(hints[i], hints[i + 1]) for i in range(0, len(hints), 2)],
                   min_area=float(values.get('marker_min_area_px', 4.0)),
                   max_area=float(values.get('marker_max_area_px', shape[0] * shape[1] / 64)),
                   max_aspect=float(values.get('marker_max_aspect', MAX_ASPECT)),
                   radius=float(values.get('marker_radius_m', 0.0)), search_px=max(int(values.get('marker_search_px', 14)), 6))

    def calibrate(self, still: np.ndarray, colour: ColourRange, lens: Lens) -> SurfaceCalibration | None:
        calibrator = SurfaceCalibrator(markers=[(x, y) for x, y in self.markers.tolist()], colour=colour, lens=lens,
                                       min_area=self.min_area, max_area=self.max_area, max_aspect=self.max_aspect,
                                       search_px=self.search_px, min_markers=min(4, len(self.markers)), hints=self.hints,
                                       marker_radius=self.radius)
        return calibrator.update(still, lambda: coarse_hsv(still))

    def measure(self, still: np.ndarray, colour: ColourRange, u: float, v: float) -> Blob | None:
        return measure(still, colour, u, v, self.search_px, min_area=self.min_area, max_area=self.max_area,
                       max_aspect=self.max_aspect)


def _find_markers(still: np.ndarray, hsv: np.ndarray, hsv_frames: Sequence[np.ndarray], values: Mapping[str, Any],
                  markers: np.ndarray, lens: Lens) -> tuple[SurfaceCalibration, ColourRange, list[float]]:
    """The surface mapping, the markers' colour and each marker's area, from the colour whose blobs fit the layout."""
    search = _MarkerSearch.from_template(values, markers, still.shape)
    best: tuple[int, _HueInterval, SurfaceCalibration] | None = None
    intervals = _hue_intervals(hsv, cv2.inRange(hsv, (0, SATURATED, DARK), (180, 255, 255)))
    for interval in intervals:
        calibration = search.calibrate(still, interval.colour(), lens)
        if calibration is not None and (best is None or calibration.markers_seen > best[0]):
            best = (calibration.markers_seen, interval, calibration)
    if best is None:
        raise SetupError(f'markers not found: {_unseen_markers(still, intervals, search)}. '
                         'Uncover them, or turn the camera until all are in the image (and check that the template '
                         'is the cell\'s), and run again.')
    _, interval, calibration = best
    colour = interval.colour()
    masks, missing = [], []
    for i, (x, y) in enumerate(markers.tolist()):
        u, v = lens.distort(*calibration.surface_to_image(x, y))
        blob = search.measure(still, colour, u, v)
        if blob is None:
            inside = 0 <= u < still.shape[1] and 0 <= v < still.shape[0]
            missing.append(f"marker {i} at ({x:g}, {y:g}) m: expected at pixel ({u:.0f}, {v:.0f}), "
                           + ('not seen there (covered, or not the colour of the others?)' if inside else 'outside the image'))
            continue
        masks.append(_blob_mask(hsv, colour, blob.u, blob.v, search.search_px))
    if missing:
        raise SetupError('not every marker is in view: ' + '; '.join(missing)
                         + '. Uncover them, or turn the camera until all are in the image, and run again.')
    pixels = np.concatenate([_pixels(hsv_frames, mask, offset) for mask, offset in masks])
    marker_colour = _colour_range(pixels, interval, surface_saturation=_surface_saturation(hsv, calibration, markers, lens),
                                  value_floor=DARK)
    return calibration, marker_colour, [float(cv2.countNonZero(mask)) for mask, _ in masks]


def _whole_image_blobs(bgr: np.ndarray, coarse: np.ndarray, colour: ColourRange, *, min_area: float, max_area: float,
                       max_aspect: float, half: int) -> list[Blob]:
    """Every blob of ``colour`` in the image that the tracker's whole-image search could take (it measures well in full)."""
    return [b for b in find_blobs(coarse, colour, min_area=min_area, max_area=max_area)
            if measure(bgr, colour, b.u, b.v, half, min_area=min_area, max_area=max_area, max_aspect=max_aspect) is not None]


def _unseen_markers(still: np.ndarray, intervals: Sequence[_HueInterval], search: _MarkerSearch) -> str:
    """Which markers the colour with the most marker-like blobs lacks, by where each is expected to appear.

    With fewer than four there is no mapping to say where a marker is: it is expected where the
    template's hints put it, or in its corner of the image (a camera looking straight down).
    """
    coarse = coarse_hsv(still)
    height, width = still.shape[:2]
    markers = search.markers
    if search.hints is None:
        expected = np.array([width / 2, height / 2]) + np.sign(markers) * np.array([width / 4, -height / 4])
        within = math.hypot(width / 4, height / 4)
    else:
        expected, within = np.array(search.hints, dtype=float), 4.0 * search.search_px
    best: list[tuple[float, float]] = []
    for interval in intervals:
        blobs = _whole_image_blobs(still, coarse, interval.colour(), min_area=search.min_area, max_area=search.max_area,
                                   max_aspect=search.max_aspect, half=search.search_px)
        if len(best) < len(blobs) <= len(markers):
            best = [(b.u, b.v) for b in blobs]
    if not best:
        return (f'no colour in the images has blobs the size of markers ({search.min_area:g}-{search.max_area:g} px; '
                f'the template has {len(markers)}, at {_format_points(markers)} m)')
    unseen = [i for i, (u, v) in enumerate(expected.tolist()) if min(math.hypot(u - bu, v - bv) for bu, bv in best) > within]
    places = '; '.join(f'marker {i} at ({markers[i][0]:g}, {markers[i][1]:g}) m, expected near pixel '
                       f'({expected[i][0]:.0f}, {expected[i][1]:.0f}): not seen' for i in unseen)
    return f'{len(best)} of the {len(markers)} markers seen in one colour' + (f'; {places}' if places else '')


def _blob_mask(hsv: np.ndarray, colour: ColourRange, u: float, v: float, half: int) -> tuple[np.ndarray, tuple[int, int]]:
    """The mask of the component of ``colour`` at (u, v), in a window, and the window's offset."""
    x0, y0 = max(0, int(u) - half), max(0, int(v) - half)
    x1, y1 = min(hsv.shape[1], int(u) + half + 1), min(hsv.shape[0], int(v) + half + 1)
    mask = colour.mask(hsv[y0:y1, x0:x1])
    _, labels, stats, _ = cv2.connectedComponentsWithStats(mask, connectivity=8)
    label = labels[min(int(v) - y0, labels.shape[0] - 1), min(int(u) - x0, labels.shape[1] - 1)]
    if label == 0:  # the centroid of a ring-like blob: its largest component
        label = 1 + int(np.argmax(stats[1:, cv2.CC_STAT_AREA]))
    return (labels == label).astype(np.uint8) * 255, (x0, y0)


@dataclass(frozen=True)
class _Candidate:
    interval: _HueInterval
    mask: np.ndarray
    """The top face's mask in the window at ``offset``."""
    offset: tuple[int, int]
    u: float
    v: float
    area: float
    value_floor: int
    """The least value that keeps the top face and leaves a darker side out (DARK: there is no side)."""


def _find_objects(hsv: np.ndarray, hsv_frames: Sequence[np.ndarray], values: Mapping[str, Any], calibration: SurfaceCalibration,
                  marker_colour: ColourRange, lens: Lens, positions: Mapping[str, tuple[float, float]]) -> list[FoundObject]:
    """Each object of the template: its blob, where it stands and its colour range."""
    specs = [_object_spec(values, name) for name in values['objects']]
    surface_saturation = _surface_saturation(hsv, calibration, _surface_points(values), lens)
    saturation_floor = max(SATURATED, min(200, surface_saturation + _ABOVE_SURFACE))
    saturated = cv2.inRange(hsv, (0, saturation_floor, DARK), (180, 255, 255))
    low, high = marker_colour.low[0], marker_colour.high[0]
    marker_hue = np.array((low + ((high - low) % 180) // 2) % 180)
    candidates: list[_Candidate] = []
    for interval in _hue_intervals(hsv, saturated):
        if interval.contains(marker_hue):
            continue  # the markers' colour is theirs
        mask = cv2.bitwise_and(saturated, interval.contains(hsv[:, :, 0]).astype(np.uint8) * 255)
        count, labels, stats, _ = cv2.connectedComponentsWithStats(mask, connectivity=8)
        for i in range(1, count):
            x, y, w, h, area = stats[i]
            if area < 8 or x == 0 or y == 0 or x + w == mask.shape[1] or y + h == mask.shape[0]:
                continue
            window = (labels[y:y + h, x:x + w] == i)
            candidates += _top_faces(hsv[y:y + h, x:x + w], window, (x, y), interval, specs, calibration, lens)
    return _assign(specs, candidates, hsv_frames, calibration, lens, positions, surface_saturation)


def _object_spec(values: Mapping[str, Any], name: str) -> ObjectSpec:
    """The object's geometry from the template (its colour, not known yet, any)."""
    if f'{name}.radius_m' not in values:
        raise SetupError(f"the template gives no '{name}.radius_m' (the height of {name}'s centre above the surface)")
    return ObjectSpec(name=name, colour=ColourRange(low=(0, 0, 0), high=(180, 255, 255)),
                      radius_m=float(values[f'{name}.radius_m']),
                      disc_radius_m=float(values.get(f'{name}.disc_radius_m', 0.0)),
                      max_aspect=float(values.get(f'{name}.max_aspect', MAX_ASPECT)))


def _seen_radius(spec: ObjectSpec) -> float:
    """The radius of what the camera sees of the object: its disc, or a ball's outline."""
    return spec.disc_radius_m if spec.disc_radius_m > 0 else spec.radius_m


def _surface_saturation(hsv: np.ndarray, calibration: SurfaceCalibration, markers: np.ndarray, lens: Lens) -> int:
    """The surface's typical saturation: the median over the markers' outline (mostly surface)."""
    outline = np.array([lens.distort(*calibration.surface_to_image(x, y)) for x, y in markers], dtype=np.float32)
    mask = np.zeros(hsv.shape[:2], np.uint8)
    cv2.fillConvexPoly(mask, cv2.convexHull(outline).astype(np.int32), 255)
    saturation = hsv[:, :, 1][mask > 0]
    return int(np.median(saturation)) if saturation.size else 0


def _top_faces(hsv: np.ndarray, component: np.ndarray, offset: tuple[int, int], interval: _HueInterval,
               specs: Sequence[ObjectSpec], calibration: SurfaceCalibration, lens: Lens) -> list[_Candidate]:
    """The blob as the top face of each object whose size it could be (at most one candidate per size)."""
    found: list[_Candidate] = []
    value = hsv[:, :, 2]
    levels = np.sort(value[component])[::-1]
    ys, xs = np.nonzero(component)
    u0, v0 = offset[0] + float(xs.mean()), offset[1] + float(ys.mean())
    for spec in specs:
        undistorted = _ideal(lens, u0, v0)
        x, y = calibration.image_to_surface(*undistorted, height=spec.radius_m)
        _, _, expected = calibration.disc_image(x, y, _seen_radius(spec), height=spec.radius_m)
        if not math.isfinite(expected) or levels.size < 0.5 * expected or levels.size > 6 * expected:
            continue
        floor = DARK
        face_size = round(expected)
        if levels.size > 1.15 * expected and np.median(levels[face_size:]) < _SIDE * np.median(levels[:face_size]):
            # A darker side around the face (a cylinder seen obliquely; a ball has none): cut midway.
            floor = (int(np.percentile(levels[face_size:], 25)) + int(np.median(levels[:face_size]))) // 2 + 1
        face = component & (value >= floor)
        count, labels, stats, centroids = cv2.connectedComponentsWithStats(face.astype(np.uint8), connectivity=8)
        if count < 2:
            continue
        best = 1 + int(np.argmax(stats[1:, cv2.CC_STAT_AREA]))
        _, _, w, h, area = stats[best]
        if not 0.6 * expected <= area <= 1.5 * expected or max(w, h) > spec.max_aspect * min(w, h) or area < 0.5 * w * h:
            continue
        u, v = offset[0] + float(centroids[best][0]), offset[1] + float(centroids[best][1])
        if any(math.hypot(c.u - u, c.v - v) < 2 and c.area == area for c in found):
            continue
        found.append(_Candidate(interval, (labels == best).astype(np.uint8) * 255, offset, u, v, float(area), floor))
    return found


def _assign(specs: Sequence[ObjectSpec], candidates: list[_Candidate], hsv_frames: Sequence[np.ndarray],
            calibration: SurfaceCalibration, lens: Lens, positions: Mapping[str, tuple[float, float]],
            surface_saturation: int) -> list[FoundObject]:
    """Each object its blob: the one nearest where it stands (``positions``), else the one blob of its size."""
    def where(spec: ObjectSpec, candidate: _Candidate) -> tuple[float, float]:
        return calibration.image_to_surface(*_ideal(lens, candidate.u, candidate.v), height=spec.radius_m)

    def fits(spec: ObjectSpec, candidate: _Candidate) -> bool:
        x, y = where(spec, candidate)
        _, _, expected = calibration.disc_image(x, y, _seen_radius(spec), height=spec.radius_m)
        return 0.6 * expected <= candidate.area <= 1.5 * expected

    chosen: dict[str, _Candidate] = {}
    for spec in specs:
        if spec.name in positions:
            x, y = positions[spec.name]
            near = sorted((math.hypot(px - x, py - y), k) for k, c in enumerate(candidates) if fits(spec, c)
                          for px, py in [where(spec, c)])
            limit = 4 * _seen_radius(spec) + 0.01
            if not near or near[0][0] > limit:
                raise SetupError(f'{spec.name} not found at ({x:g}, {y:g}) m: no blob of its size in a colour of its own '
                                 f'within {limit * 1000:.0f} mm there. Put it there (in view, uncovered) or give where it '
                                 f'stands with --at {spec.name}=X,Y (surface metres).')
            chosen[spec.name] = candidates[near[0][1]]
    taken = {id(c.interval) for c in chosen.values()}
    open_specs = [s for s in specs if s.name not in chosen]
    while open_specs:
        options = {s.name: [c for c in candidates if fits(s, c) and id(c.interval) not in taken
                            and all(c is not other for other in chosen.values())] for s in open_specs}
        sure = [s for s in open_specs if len(options[s.name]) == 1]
        if not sure:
            break
        spec = sure[0]
        chosen[spec.name] = options[spec.name][0]
        taken.add(id(chosen[spec.name].interval))
        open_specs.remove(spec)
    if open_specs:
        problems = []
        for spec in open_specs:
            left = [c for c in candidates if fits(spec, c) and id(c.interval) not in taken]
            if left:
                places = ', '.join(f'({x:.3f}, {y:.3f})' for x, y in (where(spec, c) for c in left))
                problems.append(f'{spec.name}: {len(left)} blobs fit its size, at {places} m: say which with '
                                f'--at {spec.name}=X,Y')
            else:
                problems.append(f'{spec.name}: no blob of its size (about {_expected_near_centre(spec, calibration):.0f} px) '
                                'in a colour of its own: put it on the surface, in view and uncovered '
                                '(a colour no other object, marker or the surface has)')
        raise SetupError('objects not found: ' + '; '.join(problems))
    found = []
    for spec in specs:
        candidate = chosen[spec.name]
        pixels = _pixels(hsv_frames, candidate.mask, candidate.offset)
        colour = _colour_range(pixels, candidate.interval, surface_saturation=surface_saturation,
                               value_floor=candidate.value_floor)
        x, y = where(spec, candidate)
        _, _, expected = calibration.disc_image(x, y, _seen_radius(spec), height=spec.radius_m)
        found.append(FoundObject(name=spec.name, u=candidate.u, v=candidate.v, x=x, y=y, area_px=candidate.area,
                                 expected_area_px=expected, colour=colour))
    return found


def _ideal(lens: Lens, u: float, v: float) -> tuple[float, float]:
    """An image point as the ideal pinhole camera sees it (the mapping's pixels)."""
    [(x, y)] = lens.undistort_points(np.array([[u, v]], dtype=float)).tolist()
    return x, y


def _expected_near_centre(spec: ObjectSpec, calibration: SurfaceCalibration) -> float:
    return calibration.disc_image(0.0, 0.0, _seen_radius(spec), height=spec.radius_m)[2]


def _verify(stack: np.ndarray, params: TrackerParams, lens: Lens) -> None:
    """Every frame calibrated from every marker, every object found in it once: as the tracker will use the file."""
    tracker = BlobTracker(params, lens)
    problems: dict[str, list[str]] = {}
    markers = len(params.markers)
    for i, frame in enumerate(stack):
        result = tracker.process(frame, (i + 1) * _FRAME_NS)
        if result.markers_seen < markers:
            problems.setdefault('markers', []).append(f'frame {i}: {result.markers_seen} of {markers} markers')
        seen = {s.object_name for s in result.states}
        hsv = coarse_hsv(frame)
        for spec in params.objects:
            if spec.name not in seen:
                problems.setdefault(spec.name, []).append(f'frame {i}: not found')
                continue
            blobs = _whole_image_blobs(frame, hsv, spec.colour, min_area=spec.min_area_px, max_area=spec.max_area_px,
                                       max_aspect=spec.max_aspect, half=params.search_px)
            if len(blobs) > 1:
                places = ', '.join(f'({b.u:.0f}, {b.v:.0f})' for b in blobs)
                problems.setdefault(spec.name, []).append(f'frame {i}: {len(blobs)} blobs of its colour, at pixels {places}')
    if problems:
        lines = [f"{name}: {'; '.join(found[:3])}{' ...' if len(found) > 3 else ''}" for name, found in problems.items()]
        raise SetupError('the colours found do not track every frame: ' + ' | '.join(lines)
                         + '. Keep the camera and the objects still while the frames are taken, remove other things '
                           'of the objects\' colours from view, and run again.')


_MARKER_BGR = (255, 255, 0)
_OBJECT_BGR = (255, 0, 255)
_MASK_BGR = (0, 255, 0)


def _preview(still: np.ndarray, params: TrackerParams, calibration: SurfaceCalibration, objects: Sequence[FoundObject],
             points: Sequence[tuple[float, float]], lens: Lens) -> np.ndarray:
    """What a person checks before using the file: every marker numbered, every object named, the
    outline of all that each colour range sees (anything else outlined is something the tracker might
    take for it), and the reference points the light is measured on."""
    image = still.copy()
    hsv = cv2.cvtColor(still, cv2.COLOR_BGR2HSV)
    for colour, bgr in [(params.marker_colour, _MARKER_BGR)] + [(spec.colour, _MASK_BGR) for spec in params.objects]:
        contours, _ = cv2.findContours(colour.mask(hsv), cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_NONE)
        cv2.drawContours(image, contours, -1, bgr, 1)
    for x, y in points:
        u, v = lens.distort(*calibration.surface_to_image(x, y))
        cv2.circle(image, (round(u), round(v)), 3, (0, 0, 0), -1)
        cv2.circle(image, (round(u), round(v)), 2, (255, 255, 255), -1)
    for i, (x, y) in enumerate(params.markers):
        u, v = lens.distort(*calibration.surface_to_image(x, y))
        cv2.drawMarker(image, (round(u), round(v)), _MARKER_BGR, cv2.MARKER_CROSS, 14, 1)
        _label(image, f'marker {i}', (round(u) + 8, round(v) - 8), _MARKER_BGR)
    for found in objects:
        radius = math.sqrt(found.area_px / math.pi)
        cv2.circle(image, (round(found.u), round(found.v)), round(radius + 4), _OBJECT_BGR, 1, cv2.LINE_AA)
        _label(image, found.name, (round(found.u + radius + 6), round(found.v)), _OBJECT_BGR)
    _label(image, f'{len(params.markers)} markers, {len(objects)} objects, {len(points)} reference points; '
                  'green: what each object colour sees', (6, 16), (255, 255, 255))
    return image


def _label(image: np.ndarray, text: str, at: tuple[int, int], bgr: tuple[int, int, int]) -> None:
    """Text legible on a light surface and a dark one alike: drawn over a black outline of itself."""
    cv2.putText(image, text, at, cv2.FONT_HERSHEY_SIMPLEX, 0.45, (0, 0, 0), 3, cv2.LINE_AA)
    cv2.putText(image, text, at, cv2.FONT_HERSHEY_SIMPLEX, 0.45, bgr, 1, cv2.LINE_AA)


def _format_points(points: np.ndarray) -> str:
    return ', '.join(f'({x:g}, {y:g})' for x, y in points.tolist())
