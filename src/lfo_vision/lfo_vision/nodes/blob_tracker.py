"""``blob_tracker``: camera images to object positions and velocities on ``/vision/<object>``.

Subscribes ``/camera/image_raw`` (sensor-data QoS) and ``/camera/camera_info``; publishes one
nav_msgs/Odometry per object per image it was seen in, in the surface frame (``frame_id``),
stamped with that image's stamp. Objects, their colours and the surface's markers are
parameters (``config/maze/vision.yaml`` for the maze, ``config/hockey/vision.yaml`` for the air
hockey puck and paddles seen from the humanoid's moving head); the maze's markers are read from its
layout file (``layout``), which the simulator draws them from, so the two cannot disagree. A layout
that cannot be read or lists no markers stops the node at start (exit code 2), naming it.

    ros2 run lfo_vision blob_tracker --ros-args --params-file config/maze/vision.yaml

Images it cannot use (another encoding, a size that disagrees with its data or the camera info,
an empty image, a stamp not after the last) are skipped and each cause is logged once and
counted on ``/diagnostics``, with the input rate, processing time and each object's state, and the
frames of the camera that never arrived: how many, in how many gaps of its stamps, the longest gap,
and the longest wait between two images received (one long gap with a long wait is the tracker held
up; many single frames, the transport dropping them).
The annotated image on ``/vision/debug_image`` (estimates and markers drawn on the camera image) is
made on request: while ``publish_debug_image`` is true, which can be changed while the node runs
(``ros2 param set /blob_tracker publish_debug_image true``), and only while someone subscribes, so
drawing costs nothing when nobody looks.
"""

from __future__ import annotations

import sys
import time
from collections import Counter, deque

import cv2
import numpy as np
from rclpy.node import Node
from rclpy.parameter import Parameter
from sensor_msgs.msg import CameraInfo, Image

from lfo_msgs_py import codecs, topics
from lfo_msgs_py.ros.diagnostics import DiagnosticsPublisher, Health, Level
from lfo_msgs_py.ros.endpoints import publisher, subscription
from lfo_msgs_py.ros.params import Param, ParameterError, declare_parameters
from lfo_msgs_py.ros.runner import run_node
from lfo_vision.config import tracker_params
from lfo_vision.images import image_to_bgr
from lfo_vision.lens import SUPPORTED_MODELS, Lens
from lfo_vision.tracker import BlobTracker, FrameError, FrameGaps, ObjectSpec, TrackerParams, UnseenWatch

PARAMS = (
    Param(name='frame_id', type=str, default=TrackerParams.frame_id, description='The surface frame estimates are given in.'),
    Param(name='markers', type=list[float], default=[],
          description='Surface positions (m) of the markers: x0, y0, x1, y1, ... (four or more); empty: the layout\'s.'),
    Param(name='layout', type=str, default='',
          description="The surface's layout file whose 'markers' ([x, y] each, m) are the markers (the maze's layout); "
                      'a relative path is looked up in the installed config directory. Empty: the markers parameter.'),
    Param(name='marker_pixels', type=list[float], default=[],
          description='Where each marker appears from the camera\'s nominal pose (u0, v0, ...), to tell them apart at '
                      'first sight; empty: four corner markers seen from straight above.'),
    Param(name='min_markers', type=int, default=TrackerParams.min_markers, low=3, high=64,
          description='The fewest markers the surface is mapped from (3: pose from three of four by P3P).'),
    Param(name='marker_min_area_px', type=float, default=TrackerParams.marker_min_area_px, low=1.0, high=1e6,
          description='Smallest marker blob area.'),
    Param(name='marker_max_area_px', type=float, default=TrackerParams.marker_max_area_px, low=1.0, high=1e6,
          description='Largest marker blob area.'),
    Param(name='marker_search_px', type=int, default=TrackerParams.marker_search_px, low=4, high=200,
          description='Half size of the window a marker is searched in around where it was.'),
    Param(name='marker_max_aspect', type=float, default=TrackerParams.marker_max_aspect, low=1.0, high=20.0,
          description='Longest marker blob to its width (more than 1 where the surface is seen obliquely).'),
    Param(name='marker_radius_m', type=float, default=TrackerParams.marker_radius_m, low=0.0, high=1.0,
          description='Radius of the disc markers (m); 0: not known. Known: centroids corrected for perspective, '
                      'partly hidden markers left out.'),
    Param(name='marker_max_elongation', type=float, default=TrackerParams.marker_max_elongation, low=1.0, high=100.0,
          description='With marker_radius_m: the most a marker blob may be elongated against its disc\'s image (1: the same '
                      'shape); a longer one (partly covered) is left out.'),
    Param(name='marker_max_spread_error', type=float, default=TrackerParams.marker_max_spread_error, low=0.0, high=100.0,
          description='With marker_radius_m: how far a marker blob may spread more or less than its disc\'s image (a '
                      'fraction); one beyond (merged with something of its colour) is left out.'),
    Param(name='marker_heights_m', type=list[float], default=[], low=-1.0, high=1.0,
          description='Height of each marker above the surface (m): h0, h1, ... (raised on the board\'s frame); '
                      'empty: all on the surface.'),
    Param(name='min_visible', type=float, default=TrackerParams.min_visible, low=0.0, high=1.0,
          description='Least fraction of a known disc\'s image (marker or object) a blob must cover to be used.'),
    Param(name='marker_hsv_low', type=list[int], length=3, low=0, high=255, description='Marker colour, HSV low.'),
    Param(name='marker_hsv_high', type=list[int], length=3, low=0, high=255, description='Marker colour, HSV high.'),
    Param(name='objects', type=list[str], description='Names of the objects to track (topics /vision/<name>).'),
    Param(name='reference_points', type=list[float], default=[], low=-100.0, high=100.0,
          description='Surface points (m) the light is measured at, x0, y0, x1, y1, ... (written by vision_setup); '
                      'empty: the light is taken to be the one the colour ranges were written for.'),
    Param(name='reference_bgr', type=list[float], default=[], low=0.0, high=255.0,
          description='The colour each reference point shows in the light the colour ranges were written for: '
                      'b0, g0, r0, b1, ...'),
    Param(name='calibration_period_s', type=float, default=TrackerParams.calibration_period_s, low=0.0, high=60.0,
          description='How often the surface calibration is refreshed from the markers; 0 is every image.'),
    Param(name='lost_after_s', type=float, default=TrackerParams.lost_after_s, low=0.0, high=10.0,
          description='An object not seen for this long is reported lost.'),
    Param(name='search_px', type=int, default=TrackerParams.search_px, low=4, high=200,
          description='Half size of the window searched around a prediction before the whole image.'),
    Param(name='acceleration_noise', type=float, default=TrackerParams.acceleration_noise, low=0.001, high=1000.0,
          description='Kalman filter process noise: the objects\' acceleration (m/s^2, standard deviation).'),
    Param(name='measurement_noise', type=float, default=TrackerParams.measurement_noise, low=1e-6, high=1.0,
          description='Kalman filter measurement noise (m, standard deviation).'),
    Param(name='impact_gate', type=float, default=TrackerParams.impact_gate, low=0.0, high=100.0,
          description='Innovation (standard deviations) beyond which a measurement is an impact that restarts '
                      'the velocity (a wall, a paddle); 0: never.'),
    Param(name='publish_debug_image', type=bool, default=False, read_only=False,
          description='Publish /vision/debug_image while someone subscribes; can be switched while running.'),
)


def _object_params(name: str) -> tuple[Param, ...]:
    return (
        Param(name=f'{name}.hsv_low', type=list[int], length=3, low=0, high=255, description=f'{name} colour, HSV low.'),
        Param(name=f'{name}.hsv_high', type=list[int], length=3, low=0, high=255, description=f'{name} colour, HSV high.'),
        Param(name=f'{name}.radius_m', type=float, low=0.0, high=1.0,
              description=f"Height of {name}'s centre above the surface (m)."),
        Param(name=f'{name}.min_area_px', type=float, default=ObjectSpec.min_area_px, low=1.0, high=1e6,
              description='Smallest blob area.'),
        Param(name=f'{name}.max_area_px', type=float, default=ObjectSpec.max_area_px, low=1.0, high=1e6,
              description='Largest blob area.'),
        Param(name=f'{name}.max_aspect', type=float, default=ObjectSpec.max_aspect, low=1.0, high=20.0,
              description='Longest blob to its width.'),
        Param(name=f'{name}.disc_radius_m', type=float, default=ObjectSpec.disc_radius_m, low=0.0, high=1.0,
              description=f'Radius of the disc the camera sees of {name} (m); 0: not known. Known: centroid corrected '
                          'for perspective, no estimate from a blob of it partly hidden.'),
    )


class BlobTrackerNode(Node):
    def __init__(self) -> None:
        super().__init__('blob_tracker')
        config = declare_parameters(self, PARAMS)
        if not config['objects']:
            raise ParameterError("parameter 'objects': name at least one object to track")
        values = dict(config)
        for name in config['objects']:
            try:
                topics.vision_topic(name)
            except ValueError as error:
                raise ParameterError(f"parameter 'objects': {error}") from None
            values.update(declare_parameters(self, _object_params(name)))
        try:
            self._params = tracker_params(values)
        except ValueError as error:
            raise ParameterError(str(error)) from None
        self._tracker: BlobTracker | None = None
        self._info: CameraInfo | None = None
        self._object_pubs = {spec.name: publisher(self, topics.vision_topic(spec.name)) for spec in self._params.objects}
        self._debug = publisher(self, topics.VISION_DEBUG_IMAGE)
        self._debug_on = config['publish_debug_image']
        self.add_post_set_parameters_callback(self._on_parameters_set)
        self.debug_images = 0
        subscription(self, topics.CAMERA_INFO, self._on_info)
        subscription(self, topics.CAMERA_IMAGE, self._on_image)
        self._skipped: Counter[str] = Counter()
        self._unseen = UnseenWatch(list(config['objects']))
        self.received = self.processed = 0
        self._last_stamp_ns = 0
        """The newest image's stamp: with ``images_received`` it tells how many frames of a steady camera were lost."""
        self._gaps = FrameGaps()
        self._longest_pause_s = 0.0
        """The longest wait between two images received: a tracker held up, rather than frames dropped on the way."""
        self._arrivals: deque[float] = deque(maxlen=120)
        self._durations: deque[float] = deque(maxlen=120)
        self._last_result = None
        self._diagnostics = DiagnosticsPublisher(self, hardware_id='camera', tasks={'tracking': self._health})
        self.get_logger().info(f"tracking {', '.join(config['objects'])} in the {config['frame_id']} frame")

    def _on_info(self, msg: CameraInfo) -> None:
        if self._info is None or list(msg.k) != list(self._info.k) or list(msg.d) != list(self._info.d):
            k = np.array(msg.k, dtype=float).reshape(3, 3)
            if not (k[0, 0] > 0 and k[1, 1] > 0):
                self._skip('camera_info', f'camera_info has no usable intrinsics: K = {list(msg.k)}')
                return
            if any(msg.d) and msg.distortion_model not in SUPPORTED_MODELS:
                self._skip('camera_info', f'distortion model {msg.distortion_model!r} is not one of {SUPPORTED_MODELS}')
                return
            self._tracker = BlobTracker(self._params, Lens(k, list(msg.d)))
            self.get_logger().info(f'camera intrinsics from {topics.CAMERA_INFO.name}: fx {k[0, 0]:.1f}, fy {k[1, 1]:.1f}')
        self._info = msg

    def _skip(self, cause: str, message: str) -> None:
        if not self._skipped[cause]:
            self.get_logger().warn(f'skipping images: {message} (logged once; counted on /diagnostics)')
        self._skipped[cause] += 1

    def _on_image(self, msg: Image) -> None:
        self.received += 1
        self._last_stamp_ns = msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec  # as sent, even if unusable
        self._gaps.observe(self._last_stamp_ns)
        now = time.monotonic()
        if self._arrivals:
            self._longest_pause_s = max(self._longest_pause_s, now - self._arrivals[-1])
        self._arrivals.append(now)
        if self._tracker is None or self._info is None:
            self._skip('no_camera_info', f'no {topics.CAMERA_INFO.name} received yet')
            return
        try:
            if (msg.width, msg.height) != (self._info.width, self._info.height):
                raise FrameError('size', f'image {msg.width}x{msg.height} does not match camera_info '
                                         f'{self._info.width}x{self._info.height}')
            bgr = image_to_bgr(msg)
            result = self._tracker.process(bgr, codecs.stamp_from_msg(msg.header.stamp))
        except (FrameError, codecs.EncodingError) as error:
            self._skip(getattr(error, 'cause', 'stamp'), str(error))
            return
        self.processed += 1
        self._durations.append(result.seconds)
        self._last_result = result
        for state in result.states:
            self._object_pubs[state.object_name].publish(codecs.object_state_to_msg(state))
        for name, was_found in self._unseen.observe(result):
            self._tell_unseen(name, was_found, bgr)
        for name in result.lost:
            self.get_logger().warn(f'{name} lost')
        for name in result.found:
            self.get_logger().info(f'{name} found')
        if self._debug_on and self._debug.get_subscription_count() > 0:
            self._publish_debug(msg)

    def _tell_unseen(self, name: str | None, was_found: bool, bgr: np.ndarray) -> None:
        assert self._tracker is not None
        what = 'the surface (its markers)' if name is None else name
        since = '' if name is None else ' on the surface found'
        state = 'not seen for' if was_found else 'not found in'
        self.get_logger().warn(
            f'{what} {state} {self._unseen.images} images{since}: {self._tracker.explain_unseen(bgr, name)}. If it is in view '
            'and uncovered, its colours are not the ones configured (another light, another camera): measure them '
            'with `ros2 run lfo_vision vision_setup` (README: first step on a new cell). Logged once.')

    def _on_parameters_set(self, parameters: list[Parameter]) -> None:
        for parameter in parameters:
            if parameter.name == 'publish_debug_image':
                self._debug_on = parameter.value
                self.get_logger().info(f"{topics.VISION_DEBUG_IMAGE.name} {'on' if self._debug_on else 'off'}")

    def _publish_debug(self, msg: Image) -> None:
        tracker = self._tracker
        calibration = tracker.calibration if tracker else None
        image = image_to_bgr(msg).copy()
        if calibration is not None and self._last_result is not None:
            for state in self._last_result.states:
                spec = next(s for s in self._params.objects if s.name == state.object_name)
                u, v = calibration.surface_to_image(state.x, state.y, height=spec.radius_m)
                cv2.circle(image, (round(u), round(v)), 14, (0, 255, 0), 1)
            heights = self._params.marker_heights_m or (0.0,) * len(self._params.markers)
            for (x, y), height in zip(self._params.markers, heights, strict=True):
                u, v = calibration.surface_to_image(x, y, height=height)
                cv2.drawMarker(image, (round(u), round(v)), (0, 255, 255), cv2.MARKER_CROSS, 12)
        out = Image(height=image.shape[0], width=image.shape[1], encoding='bgr8', step=image.shape[1] * 3)
        out.header = msg.header
        out.data.frombytes(image.data)
        self._debug.publish(out)
        self.debug_images += 1

    def _health(self) -> Health:
        now = time.monotonic()
        recent = [t for t in self._arrivals if now - t < 2.0]
        rate = (len(recent) - 1) / (recent[-1] - recent[0]) if len(recent) > 1 and recent[-1] > recent[0] else 0.0
        durations = sorted(self._durations)
        values: dict[str, object] = {
            'input_rate_hz': f'{rate:.1f}', 'images_received': self.received, 'images_processed': self.processed,
            'last_image_stamp_ns': self._last_stamp_ns,
            'frames_missed': self._gaps.missed, 'frame_gaps': self._gaps.gaps, 'longest_gap_frames': self._gaps.longest,
            'longest_pause_ms': f'{self._longest_pause_s * 1e3:.1f}',
            'processing_ms_median': f'{durations[len(durations) // 2] * 1e3:.3f}' if durations else '-',
            'processing_ms_max': f'{durations[-1] * 1e3:.3f}' if durations else '-',
            'debug_images_published': self.debug_images,
            **{f'skipped_{cause}': count for cause, count in self._skipped.items()},
        }
        tracker, result = self._tracker, self._last_result
        if tracker is None or result is None:
            return Health(level=Level.WARN, message='waiting for camera images and camera_info', values=values)
        lost = [s.name for s in self._params.objects if tracker.lost(s.name)]
        values['markers_seen'] = result.markers_seen
        if tracker.illuminant is not None:  # the light against the set-up's: how far the colour ranges are stretched
            values['light_gains_bgr'] = ' '.join(f'{g:.2f}' for g in tracker.illuminant.gains)
        values.update({f'{s.name}': 'lost' if s.name in lost else 'tracked' for s in self._params.objects})
        if not result.calibrated:
            return Health(level=Level.ERROR, message=f'surface not found: fewer than {self._params.min_markers} markers visible',
                          values=values)
        if lost:
            return Health(level=Level.WARN, message=f"lost: {', '.join(lost)}", values=values)
        return Health(level=Level.OK, message='tracking', values=values)


def main() -> None:
    sys.exit(run_node(BlobTrackerNode, name='blob_tracker'))
