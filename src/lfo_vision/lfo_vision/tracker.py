"""Colour-blob tracking: camera images in, object positions and velocities on the surface out.

Per image: refresh the surface calibration from the markers (every ``calibration_period_s``; 0: every
image, for a camera that moves; between refreshes the last one moved on as the board is seen to turn, below),
then for each object search a small window around where its filter predicts it, falling back to
the whole image (found at a quarter of the resolution, measured in full) when it is not there, in
which case its filter restarts where it is found rather than average two places;
map the blob's centroid through the plane at the object's centre height; and fuse it in that
object's constant-velocity Kalman filter. An
estimate is only ever produced from the image it is stamped with: an object not seen in a frame
yields nothing for that frame, and after ``lost_after_s`` without a sighting it is reported lost
and its filter restarts when it is seen again.

With reference colours of the surface configured, the light is measured at each calibration
refresh and taken out of every window before its colour test (:mod:`lfo_vision.lighting`), so the
colour boxes, written for the light of the set-up, hold as the room's light dims, brightens,
takes a cast or drifts.

Calibrating every image makes tracking cost 0.37-0.41 ms an image against a 0.2 ms goal (four marker
windows, their checks, the fit), so the maze's mapping is refreshed every third image; but its board
turns, and at the driver's 0.5 rad/s a mapping two images old puts the marble up to 1.2 mm off
(0.72-1.20 mm worst on straight runs against 0.16 mm calibrating every image). Carrying the last two
refreshes' rate on in time is right while the board keeps turning and wrong when it starts or stops,
which is most of the time: the driver's moves last a tenth of a second, two refreshes. It lags a start
as the stale mapping does and overshoots a stop by as much (worst 0.78 mm, 0.35-0.40 mm on the frames
after impacts where the stale mapping had 0.16, and on a demonstrated game's small, jerky tilts a worse
99th percentile, 0.24 mm against 0.20). So how far the board went is measured in each image, not
assumed, in one marker window (0.04 ms, as an object's own): while the last two refreshes differ, the
marker they moved most is looked for, and the mapping is moved on by as much of their change as that
marker has moved along it since the last one, at most twice that change (``MAX_CARRIED``: a move that
began within the last interval showed only part of its rate there). While they agree (a still board: the
markers' noise moves none by a tenth of a pixel between refreshes, at twice the simulated sensor's noise
either), one of two neighbouring markers in turn is looked for where they have it. Either marker found a
quarter of a pixel (``OFF_PX``) from where the mapping puts it shows the board moving otherwise than the
last two refreshes did (starting to turn, turning back, about another axis, faster than twice), and the
mapping is refreshed from that image at once: moved on along the old change, a demonstrated game's board
turning about a new axis was 0.69 mm off where the stale mapping was 0.21, and without a refresh at a
start, a start just after a refresh went unseen for two images (1.17 mm worst in the same run with the
refreshes one or two images later). A still board's mapping is the last refresh's, exactly as before,
and a camera calibrated every image (the hockey cell's) never watches a marker. The homography is moved
on entry by entry rather than through the surface's pose: over the hundredths of a radian between
refreshes it is linear in the pose but for the square of that angle (parts in ten thousand), and a pose
would cost a decomposition per refresh and a fit that is no longer the markers' own. How far the mapping
moved is measured in the image it serves, so an estimate is still made from its own image alone.
Measured on the marble run into the walls while the tilt ramps at 0.5 rad/s (test_mapping), with the
refreshes at each of their three phases: worst on straight runs 0.19-0.20 mm (every image 0.16), RMS
0.08 mm (0.075-0.078; the stale mapping 0.105-0.12), 0.14-0.16 mm on the three frames after each stop
(0.14-0.15), 0.16-0.17 mm on the two after each impact (0.16); on two demonstrated games worst 0.25 and
0.39 mm (0.22 and 0.19; stale 0.39 both), RMS 0.085 mm (0.082; 0.088), 99th percentile 0.18-0.19 mm
(0.16-0.17; 0.20), with 9 refreshes of 509 made early. Tracking at the shipped refresh costs 0.165-0.18
ms a frame (0.09-0.11 with the stale mapping): the watched window.

Nothing here is marble-specific: objects, colours and the surface's markers are configuration,
so the air hockey table's puck and paddles are tracked by the same code.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import cv2
import numpy as np

from lfo_msgs_py.frames import BOARD
from lfo_msgs_py.values import ObjectState
from lfo_vision.blobs import COARSE_SCALE, MAX_ASPECT, Blob, ColourRange, coarse_hsv, find_blobs, measure
from lfo_vision.calibration import MarkerWatch, SurfaceCalibration, SurfaceCalibrator
from lfo_vision.kalman import ConstantVelocityFilter
from lfo_vision.lens import Lens
from lfo_vision.lighting import Illuminant, relaxed

__all__ = ['BlobTracker', 'FrameError', 'FrameGaps', 'ObjectSpec', 'TrackerParams', 'TrackingResult', 'UnseenWatch']


class FrameError(ValueError):
    """An image that cannot be tracked; ``cause`` groups them so each is logged once."""

    def __init__(self, cause: str, message: str) -> None:
        super().__init__(message)
        self.cause = cause


@dataclass(frozen=True, kw_only=True)
class ObjectSpec:
    name: str
    colour: ColourRange
    radius_m: float
    """The object's centre height above the surface (a ball's radius, a puck's half height)."""
    min_area_px: float = 20.0
    max_area_px: float = 5000.0
    max_aspect: float = MAX_ASPECT
    """Longest blob to width: more than a disc's 1 where the camera sees the object's plane obliquely."""
    disc_radius_m: float = 0.0
    """The radius of the disc the camera sees of the object (a puck's top face), if it is one; 0: not
    known. Known, the blob's centroid is corrected for perspective and a blob smaller than
    ``min_visible`` of the disc's image is taken for the object partly hidden: no estimate from it."""


@dataclass(frozen=True, kw_only=True)
class TrackerParams:
    frame_id: str = BOARD
    markers: tuple[tuple[float, float], ...]
    marker_colour: ColourRange
    marker_min_area_px: float = 20.0
    marker_max_area_px: float = 400.0
    marker_max_aspect: float = MAX_ASPECT
    marker_search_px: int = 14
    """Half size of the window a marker is searched in around where the last mapping puts it."""
    marker_pixels: tuple[tuple[float, float], ...] | None = None
    """Where each marker appears from the camera's nominal pose, to tell them apart at first sight;
    None: four corner markers, by the image corner they are in (a camera looking straight down)."""
    min_markers: int = 3
    """The fewest markers a mapping is made from: 3 solves the pose from three (P3P) when one of four is hidden."""
    marker_radius_m: float = 0.0
    """The markers' radius, if they are discs; 0: not known. Known, their centroids are corrected for
    perspective and a marker partly hidden is not used (:mod:`lfo_vision.calibration`)."""
    marker_heights_m: tuple[float, ...] = ()
    """Each marker's height above the surface (m; one per marker), for markers raised on the board's frame;
    empty: all on the surface. Raised markers are used as the 3D points they are (:mod:`lfo_vision.calibration`)."""
    min_visible: float = 0.9
    """The least fraction of a disc's image (marker or object of known radius) a blob must cover to be used."""
    marker_max_elongation: float = 1.15
    """With ``marker_radius_m`` known: the most a marker's blob may be elongated against its disc's image
    (the ratio of its spreads along the image's axes; 1: the same shape), as a partly covered one is."""
    marker_max_spread_error: float = 0.25
    """With ``marker_radius_m`` known: how far a marker's blob may spread more or less than its disc's image
    (a fraction), as one merged with something of its colour does."""
    objects: tuple[ObjectSpec, ...]
    reference_points: tuple[tuple[float, float], ...] = ()
    """Surface points (m) the light is measured at (:func:`lfo_vision.lighting.choose_reference_points`); empty:
    the light is taken to be the one the colour boxes were written for."""
    reference_bgr: tuple[tuple[float, float, float], ...] = ()
    """The colour (b, g, r) each reference point shows in that light."""
    calibration_period_s: float = 0.05
    lost_after_s: float = 0.1
    search_px: int = 24
    acceleration_noise: float = 3.0
    measurement_noise: float = 3e-4
    initial_velocity_std: float = 0.3
    impact_gate: float = 3.0
    """How far (standard deviations of the predicted spread) a measurement must be from where the
    filter predicts it to be taken for an impact, which restarts the velocity (:mod:`lfo_vision.kalman`); 0: never."""


@dataclass
class _Track:
    spec: ObjectSpec
    filter: ConstantVelocityFilter
    last_seen_ns: int | None = None
    lost: bool = True


@dataclass(frozen=True, kw_only=True)
class TrackingResult:
    states: list[ObjectState]
    lost: list[str]
    """Objects that became lost with this image."""
    found: list[str]
    """Objects seen again with this image after being lost (or seen for the first time)."""
    calibrated: bool
    markers_seen: int
    full_frame_searches: int
    seconds: float = field(default=0.0)


RELIGHT = 0.1
"""A change of a channel's gain by more than this since the markers were found is light they were not found
in (the first image, a lamp switched on): they are found again, in the light measured."""
OFF_PX = 0.25
"""px: a watched marker this far from where the mapping between refreshes puts it shows the board moving otherwise
(the markers' noise between images is under a tenth of a pixel): the mapping is refreshed from that image."""
MAX_CARRIED = 2.0
"""The most the mapping is moved on between refreshes, in changes between the last two (further: refreshed): a move
at a steady rate that began one image before a refresh every third image has moved twice as far two images on."""
LIGHT_PERIOD_S = 0.05
"""The light is measured at most this often: it changes over seconds, and a camera that moves is
recalibrated at every image."""


class _CoarseImages:
    """One frame's coarse HSV image in each light correction asked for, each made at most once and only if asked."""

    def __init__(self, bgr: np.ndarray) -> None:
        self._bgr = bgr
        self._made: list[tuple[np.ndarray | None, np.ndarray]] = []

    def __call__(self, lut: np.ndarray | None) -> np.ndarray:
        for made_for, hsv in self._made:
            if made_for is lut:
                return hsv
        hsv = coarse_hsv(self._bgr, lut)
        self._made.append((lut, hsv))
        return hsv


def _calibrator(params: TrackerParams, lens: Lens, colour: ColourRange) -> SurfaceCalibrator:
    return SurfaceCalibrator(
        markers=params.markers, colour=colour, lens=lens,
        min_area=params.marker_min_area_px, max_area=params.marker_max_area_px, max_aspect=params.marker_max_aspect,
        min_markers=params.min_markers, hints=params.marker_pixels, search_px=params.marker_search_px,
        marker_radius=params.marker_radius_m, min_visible=params.min_visible,
        max_elongation=params.marker_max_elongation, max_spread_error=params.marker_max_spread_error,
        heights=params.marker_heights_m)


class BlobTracker:
    def __init__(self, params: TrackerParams, lens: Lens) -> None:
        self.params = params
        self._lens = lens
        self._calibrator = _calibrator(params, lens, params.marker_colour)
        self._illuminant: Illuminant | None = None
        self._first_sight: SurfaceCalibrator | None = None
        if params.reference_points or params.reference_bgr:
            self._illuminant = Illuminant(params.reference_points, params.reference_bgr, lens=lens)
            self._first_sight = _calibrator(params, lens, relaxed(params.marker_colour))
        self._tracks = [
            _Track(o, ConstantVelocityFilter(acceleration_noise=params.acceleration_noise,
                                             measurement_noise=params.measurement_noise,
                                             initial_velocity_std=params.initial_velocity_std,
                                             impact_gate=params.impact_gate))
            for o in params.objects
        ]
        self._calibration: SurfaceCalibration | None = None
        """The last refresh's mapping."""
        self._calibrated_ns: int | None = None
        self._motion: tuple[SurfaceCalibration, MarkerWatch, int] | None = None
        """The refresh before the last, the marker that moved most between them and the ns between them, while the
        surface moves."""
        self._frame_calibration: SurfaceCalibration | None = None
        self._still: tuple[MarkerWatch, ...] = ()
        """Markers watched for the surface starting to move, while it was still at the last two refreshes."""
        self._since_refresh = 0
        self._lit_ns: int | None = None
        self._light_next = False
        self._last_stamp_ns: int | None = None

    @property
    def calibration(self) -> SurfaceCalibration | None:
        """The mapping the last image was tracked with: its refresh's, or the last one moved on as that image shows."""
        return self._frame_calibration

    @property
    def illuminant(self) -> Illuminant | None:
        """The light as last measured, if reference colours are configured."""
        return self._illuminant

    @property
    def _lut(self) -> np.ndarray | None:
        return None if self._illuminant is None else self._illuminant.lut

    def lost(self, name: str) -> bool:
        return next(t.lost for t in self._tracks if t.spec.name == name)

    def process(self, bgr: np.ndarray, stamp_ns: int) -> TrackingResult:
        """Track every object in one bgr8 image taken at ``stamp_ns``."""
        started = time.perf_counter()
        if bgr.ndim != 3 or bgr.shape[2] != 3 or bgr.dtype != np.uint8 or bgr.size == 0:
            raise FrameError('shape', f'expected an HxWx3 uint8 image, got {bgr.shape} {bgr.dtype}')
        if self._last_stamp_ns is not None and stamp_ns <= self._last_stamp_ns:
            raise FrameError('out_of_order', f'image stamp {stamp_ns} ns is not after the last one ({self._last_stamp_ns} ns)')
        self._last_stamp_ns = stamp_ns

        coarse = _CoarseImages(bgr)
        period_ns = self.params.calibration_period_s * 1e9
        due = self._calibrated_ns is None or stamp_ns - self._calibrated_ns >= period_ns or self._calibration is None
        calibration = None if due else self._between(bgr, stamp_ns)
        if calibration is None:
            calibration = self._calibrate(bgr, coarse, stamp_ns)
            self._motion = self._watch(calibration, stamp_ns, period_ns)
            self._still = () if self._motion is not None or calibration is None or period_ns <= 0 else \
                self._calibrator.still(calibration)
            self._calibration, self._calibrated_ns = calibration, stamp_ns
            self._since_refresh = 0
        else:
            if self._light_next:  # the calibration's phase kept: its refreshes fall on the frames they did
                relit = self._measure_light(bgr, coarse, calibration, stamp_ns)
                if relit is not calibration:  # the markers found again in this image: the motion before is not its
                    self._calibration = calibration = relit
                    self._motion = None
        self._frame_calibration = calibration
        lut = self._lut

        states, lost, found, full_searches = [], [], [], 0
        for track in self._tracks:
            seen, elsewhere = None, False
            if calibration is not None:
                seen = self._search_window(bgr, track, calibration, stamp_ns, lut)
                if seen is None:
                    full_searches += 1
                    seen = self._search_whole(bgr, coarse(lut), track, lut)
                    elsewhere = seen is not None and track.filter.initialised
            position = None if seen is None else self._to_surface(calibration, track.spec, seen)
            if position is None:
                unseen_ns = stamp_ns - (track.last_seen_ns or 0)
                if not track.lost and unseen_ns > self.params.lost_after_s * 1e9:
                    track.lost = True
                    track.filter.reset()
                    lost.append(track.spec.name)
                continue
            x, y = position
            if elsewhere:  # not where its filter had it (put there by hand, knocked away): start again there
                track.filter.reset()
            track_dt = 0.0 if track.last_seen_ns is None else (stamp_ns - track.last_seen_ns) / 1e9
            if track.lost:
                found.append(track.spec.name)
                track.lost = False
            track.filter.update(x, y, track_dt)
            track.last_seen_ns = stamp_ns
            fx, fy, fvx, fvy = track.filter.state()
            position_cov, velocity_cov = track.filter.covariances()
            states.append(ObjectState(stamp_ns=stamp_ns, frame_id=self.params.frame_id, object_name=track.spec.name,
                                      x=fx, y=fy, vx=fvx, vy=fvy, position_covariance=position_cov,
                                      velocity_covariance=velocity_cov))
        return TrackingResult(states=states, lost=lost, found=found, calibrated=calibration is not None,
                              markers_seen=calibration.markers_seen if calibration else 0,
                              full_frame_searches=full_searches, seconds=time.perf_counter() - started)

    def explain_unseen(self, bgr: np.ndarray, name: str | None = None) -> str:
        """Why object ``name`` (None: the surface's markers) is not found in ``bgr``, for a person to act on.

        Made on demand, when the caller decides to tell someone: a colour range that matches
        nothing (set up in another light, the object not in view) is told from one that matches
        blobs of the wrong size or shape (set up for another camera distance, another object).
        """
        if name is None:
            colour, low, high = self.params.marker_colour, self.params.marker_min_area_px, self.params.marker_max_area_px
            owner, needed = "the markers'", f'{self.params.min_markers} of the {len(self.params.markers)} markers'
        else:
            spec = next(t.spec for t in self._tracks if t.spec.name == name)
            colour, low, high, owner, needed = spec.colour, spec.min_area_px, spec.max_area_px, f"{name}'s", 'one blob'
        mask = colour.mask(coarse_hsv(bgr, self._lut))
        _, _, stats, _ = cv2.connectedComponentsWithStats(mask, connectivity=8)
        areas = sorted((int(a) * COARSE_SCALE * COARSE_SCALE for a in stats[1:, cv2.CC_STAT_AREA]), reverse=True)
        box = f'HSV {list(colour.low)}..{list(colour.high)}'
        if not areas:
            return f'{owner} colour range ({box}) matches no pixel of the image'
        sizes = ', '.join(str(a) for a in areas[:5]) + (', ...' if len(areas) > 5 else '')
        return (f'{owner} colour range ({box}) matches {len(areas)} blob(s) of about {sizes} px, where {needed} '
                f'of {low:.0f}-{high:.0f} px, round, were expected')

    def _watch(self, calibration: SurfaceCalibration | None, stamp_ns: int,
               period_ns: float) -> tuple[SurfaceCalibration, MarkerWatch, int] | None:
        """The last refresh and the marker to watch until the next one, if the mapping moved between it and ``calibration``.

        Not between refreshes further apart than one and a half periods (one failed), nor between
        mappings from different numbers of markers (they differ by their errors, not by motion).
        """
        last, last_ns = self._calibration, self._calibrated_ns
        if calibration is None or last is None or last_ns is None or not 0 < stamp_ns - last_ns <= 1.5 * period_ns:
            return None
        if last.markers_seen != calibration.markers_seen:
            return None
        watch = self._calibrator.watch(last, calibration)
        return None if watch is None else (last, watch, stamp_ns - last_ns)

    def _between(self, bgr: np.ndarray, stamp_ns: int) -> SurfaceCalibration | None:
        """The mapping for ``bgr`` between refreshes: the last one, moved on as far as the watched marker shows it went.

        None if the marker shows the board moving otherwise than the last two refreshes did (starting
        to turn, turning back, about another axis): the mapping is to be refreshed from ``bgr``.
        """
        calibration, motion, calibrated_ns = self._calibration, self._motion, self._calibrated_ns
        assert calibration is not None and calibrated_ns is not None
        if self._still:
            self._since_refresh += 1
            moved = self._calibrator.moved_px(bgr, self._still[self._since_refresh % len(self._still)])
            return None if moved > OFF_PX else calibration
        if motion is None:
            return calibration
        earlier, watch, span_ns = motion
        seen = self._calibrator.motion_seen(bgr, watch, (stamp_ns - calibrated_ns) / span_ns)
        if seen is None:
            return calibration
        made, across = seen
        carried = min(max(made, 0.0), MAX_CARRIED)
        if math.hypot(across, (made - carried) * math.hypot(*watch.change)) > OFF_PX:
            return None
        return calibration if carried == 0 else calibration.carried_on(earlier, carried)

    def _calibrate(self, bgr: np.ndarray, coarse: _CoarseImages, stamp_ns: int) -> SurfaceCalibration | None:
        """The surface's mapping from the markers and, through it, the light at the reference points.

        The markers are looked for in the last light measured (light drifts slowly), and if they
        are not there (the first image, a lamp switched on) in the boxes any light leaves them in.
        Found in a light other than the one then measured, they are found again in it: a marker's
        box cuts its blob's dim edge as an object's does. Found at first sight in their own boxes,
        the light is near the set-up's, which the objects are searched in; it is measured with the
        next image, so that a first sight costs what it did without reference colours.
        """
        lut = self._lut
        calibration = self._calibrator.update(bgr, lambda: coarse(lut), lut=lut)
        illuminant = self._illuminant
        if illuminant is None:
            return calibration
        if calibration is None:
            assert self._first_sight is not None
            calibration = self._first_sight.update(bgr, lambda: coarse(None))
        elif self._calibrated_ns is None:
            self._light_next = True
            return calibration
        elif self._lit_ns is not None and stamp_ns - self._lit_ns < LIGHT_PERIOD_S * 1e9:
            return calibration
        return self._measure_light(bgr, coarse, calibration, stamp_ns)

    def _measure_light(self, bgr: np.ndarray, coarse: _CoarseImages, calibration: SurfaceCalibration | None,
                       stamp_ns: int) -> SurfaceCalibration | None:
        """The light at the reference points through ``calibration``; the markers found again if it is not the light
        they were found in."""
        illuminant = self._illuminant
        assert illuminant is not None
        self._light_next = False
        before = illuminant.gains
        if calibration is None or not illuminant.update(bgr, calibration):
            return calibration
        self._lit_ns = stamp_ns
        if max(abs(now / then - 1.0) for now, then in zip(illuminant.gains, before, strict=True)) > RELIGHT:
            lut = self._lut
            calibration = self._calibrator.update(bgr, lambda: coarse(lut), lut=lut)
        return calibration

    def _to_surface(self, calibration: SurfaceCalibration | None, spec: ObjectSpec, blob: Blob) -> tuple[float, float] | None:
        """The object's position on the surface from its blob; None if the blob is a disc partly hidden."""
        assert calibration is not None
        x, y = calibration.image_to_surface(blob.u, blob.v, height=spec.radius_m)
        if spec.disc_radius_m <= 0:
            return x, y
        # The shift of the disc's centroid from its centre's image barely changes over the few
        # millimetres it moves the estimate, so it is taken where the uncorrected centroid maps.
        u, v, area = calibration.disc_image(x, y, spec.disc_radius_m, height=spec.radius_m)
        if not blob.area >= self.params.min_visible * area:  # NaN (a degenerate mapping) is no disc either
            return None
        centre_u, centre_v = calibration.surface_to_image(x, y, height=spec.radius_m)
        return calibration.image_to_surface(blob.u - (u - centre_u), blob.v - (v - centre_v), height=spec.radius_m)

    def _search_window(self, bgr: np.ndarray, track: _Track, calibration: SurfaceCalibration, stamp_ns: int,
                       lut: np.ndarray | None) -> Blob | None:
        """The object near where its filter predicts it now, or None."""
        if track.lost or not track.filter.initialised or track.last_seen_ns is None:
            return None
        x, y = track.filter.predict_position((stamp_ns - track.last_seen_ns) / 1e9)
        u, v = self._lens.distort(*calibration.surface_to_image(x, y, height=track.spec.radius_m))
        spec = track.spec
        return self._lens.undistort(measure(bgr, spec.colour, u, v, self.params.search_px, min_area=spec.min_area_px,
                                            max_area=spec.max_area_px, max_aspect=spec.max_aspect, lut=lut))

    def _search_whole(self, bgr: np.ndarray, hsv: np.ndarray, track: _Track, lut: np.ndarray | None) -> Blob | None:
        """The object anywhere: candidates in the coarse image, the largest that measures well in full."""
        spec = track.spec
        for candidate in sorted(find_blobs(hsv, spec.colour, min_area=spec.min_area_px, max_area=spec.max_area_px),
                                key=lambda b: -b.area):
            blob = measure(bgr, spec.colour, candidate.u, candidate.v, self.params.search_px,
                           min_area=spec.min_area_px, max_area=spec.max_area_px, max_aspect=spec.max_aspect, lut=lut)
            if blob is not None:
                return self._lens.undistort(blob)
        return None


class UnseenWatch:
    """What has gone unseen long enough to tell a person about, each once: the surface, then each object.

    ``/diagnostics`` says "lost" for as long as it lasts; a person starting a new cell reads the log,
    and an object whose colour range was set up in another light, or a board whose markers are
    covered, should be said there once with what to do (:meth:`BlobTracker.explain_unseen`), not
    every frame. Images are counted, not seconds: a loaded machine drops frames, not evidence.
    """

    def __init__(self, names: list[str], *, images: int = 120) -> None:
        self.images = images
        """Consecutive images without a sighting before it is told (120: two seconds of a 60 Hz camera)."""
        self._unseen = dict.fromkeys([None, *names], 0)
        self._found: set[str | None] = set()
        self._told: set[str | None] = set()

    def observe(self, result: TrackingResult) -> list[tuple[str | None, bool]]:
        """What to tell about after this image: (name or None for the surface, whether it was ever found)."""
        seen: set[str | None] = {state.object_name for state in result.states}
        if result.calibrated:
            seen.add(None)
        tell = []
        for name in self._unseen:
            if name in seen:
                self._unseen[name] = 0
                self._found.add(name)
            elif result.calibrated or name is None:  # an object is only looked for on a surface found
                self._unseen[name] += 1
                if self._unseen[name] >= self.images and name not in self._told:
                    self._told.add(name)
                    tell.append((name, name in self._found))
        return tell



class FrameGaps:
    """The frames of a steady camera that never arrived, told from the gaps in the stamps of those that did.

    Counting received images against the camera's own count needs both ends' figures at one moment; the
    stamps alone say it here, and how: one long gap is the receiver held up (its process not scheduled
    while the queue filled), many single frames are the transport dropping them. The frame period is the
    smallest step between consecutive stamps seen so far; a step of more than 1.5 periods missed the frames
    in between. Stamps that go back (a simulator restarted, a bag played again) start the count's reference
    afresh, counting nothing.
    """

    def __init__(self) -> None:
        self.missed = 0
        """Frames missed in all gaps."""
        self.gaps = 0
        """Separate gaps (a run of consecutive frames missed is one)."""
        self.longest = 0
        """The most consecutive frames missed."""
        self._last_ns: int | None = None
        self._period_ns: int | None = None

    def observe(self, stamp_ns: int) -> None:
        last, self._last_ns = self._last_ns, stamp_ns
        if last is None or stamp_ns <= last:
            return
        step = stamp_ns - last
        if self._period_ns is None or step < self._period_ns:
            self._period_ns = step
            return
        if step > 1.5 * self._period_ns:
            missed = round(step / self._period_ns) - 1
            self.missed += missed
            self.gaps += 1
            self.longest = max(self.longest, missed)
