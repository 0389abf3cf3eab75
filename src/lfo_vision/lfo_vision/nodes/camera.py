"""``camera``: an OpenCV capture device published as ``/camera/image_raw`` and ``/camera/camera_info``.

The overhead camera of a real cell: a V4L2 device (an index such as ``0`` or a path such as
``/dev/video0``) or a video file (for tests and replays), with the intrinsics from a calibration
file in the camera_calibration format (``config/maze/camera.yaml``). Images are bgr8 with sensor-data
QoS; each camera info carries its image's stamp.

    ros2 run lfo_vision camera --ros-args -p device:=/dev/video0 -p calibration_file:=/path/camera.yaml

A device that cannot be opened at start-up is an error (exit code 2); one that stops delivering
frames is reported on ``/diagnostics`` and reopened. A video file plays at its own frame rate (or
``rate_hz``) and, at its end, loops or stops publishing as ``loop`` says.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import cv2
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from sensor_msgs.msg import Image

from lfo_msgs_py import frames, topics
from lfo_msgs_py.config import ConfigNotFound, resolve_config_path
from lfo_msgs_py.ros.diagnostics import DiagnosticsPublisher, Health, Level
from lfo_msgs_py.ros.endpoints import publisher
from lfo_msgs_py.ros.params import Param, ParameterError, declare_parameters
from lfo_msgs_py.ros.runner import run_node
from lfo_vision.camera_info import CalibrationError, calibration_to_msg, load_calibration

PARAMS = (
    Param(name='device', type=str, description='V4L2 index (0), device path (/dev/video0) or video file.'),
    Param(name='calibration_file', type=str, default='maze/camera.yaml',
          description='Camera calibration YAML; a relative path is looked up in the installed config directory.'),
    Param(name='frame_id', type=str, default=frames.CAMERA_OPTICAL, description='Frame of the images.'),
    Param(name='rate_hz', type=float, default=0.0, low=0.0, high=1000.0,
          description="Frames per second to publish at; 0 is the device's or file's own rate."),
    Param(name='loop', type=bool, default=False, description='Restart a video file at its end.'),
    Param(name='reopen_period_s', type=float, default=1.0, low=0.05, high=60.0,
          description='How often to try reopening a device that stopped delivering frames.'),
)


class CameraNode(Node):
    def __init__(self) -> None:
        super().__init__('camera')
        config = declare_parameters(self, PARAMS)
        try:
            self._calibration = load_calibration(resolve_config_path(config['calibration_file']))
        except (CalibrationError, ConfigNotFound) as error:
            raise ParameterError(f"parameter 'calibration_file': {error}") from None
        self._device = config['device']
        self._is_file = Path(self._device).is_file()
        self._config = config
        self._capture = self._open()
        if self._capture is None:
            raise ParameterError(f"parameter 'device': cannot open {self._device!r} as a camera or video file")
        rate = config['rate_hz'] or self._capture.get(cv2.CAP_PROP_FPS) or 30.0
        self._info = calibration_to_msg(self._calibration, frame_id=config['frame_id'])
        self._image_pub = publisher(self, topics.CAMERA_IMAGE)
        self._info_pub = publisher(self, topics.CAMERA_INFO)
        self.published = 0
        self._failing_since: float | None = None
        self._last_reopen_s = 0.0
        self._ended = False
        self.create_timer(1.0 / rate, self._grab, clock=Clock(clock_type=ClockType.STEADY_TIME))
        self._diagnostics = DiagnosticsPublisher(self, hardware_id=self._device, tasks={'camera': self._health})
        self.get_logger().info(f'publishing {self._device} at {rate:g} Hz with calibration {self._calibration.name}')

    def _open(self) -> cv2.VideoCapture | None:
        source: int | str = int(self._device) if self._device.isdigit() else self._device
        capture = cv2.VideoCapture(source)
        return capture if capture.isOpened() else None

    def _grab(self) -> None:
        if self._ended:
            return
        ok, frame = self._capture.read() if self._capture is not None else (False, None)
        if not ok and self._is_file:
            if not self._config['loop']:
                self._ended = True
                self.get_logger().info(f'end of {self._device}: {self.published} frames published')
                return
            self._capture.set(cv2.CAP_PROP_POS_FRAMES, 0)  # type: ignore[union-attr]
            ok, frame = self._capture.read()  # type: ignore[union-attr]
        if not ok:
            self._recover()
            return
        if self._failing_since is not None:
            self.get_logger().info(f'{self._device} delivering frames again')
            self._failing_since = None
        if frame.shape[1] != self._calibration.width or frame.shape[0] != self._calibration.height:
            self.get_logger().error(
                f'{self._device} delivers {frame.shape[1]}x{frame.shape[0]} images but the calibration is for '
                f'{self._calibration.width}x{self._calibration.height}', throttle_duration_sec=5.0)
            return
        stamp = self.get_clock().now().to_msg()
        image = Image(height=frame.shape[0], width=frame.shape[1], encoding='bgr8', step=frame.shape[1] * 3)
        image.header.stamp = stamp
        image.header.frame_id = self._config['frame_id']
        image.data.frombytes(frame.data)
        self._info.header.stamp = stamp
        self._image_pub.publish(image)
        self._info_pub.publish(self._info)
        self.published += 1

    def _recover(self) -> None:
        """Reopen a device that stopped delivering frames, at most every ``reopen_period_s``."""
        now = time.monotonic()
        if self._failing_since is None:
            self._failing_since = now
            self.get_logger().error(f'{self._device} stopped delivering frames; reopening')
        if now - self._last_reopen_s < self._config['reopen_period_s']:
            return
        self._last_reopen_s = now
        if self._capture is not None:
            self._capture.release()
        self._capture = self._open()

    def _health(self) -> Health:
        values = {'device': self._device, 'frames_published': self.published}
        if self._failing_since is not None:
            return Health(level=Level.ERROR, message='no frames from the device', values=values)
        if self._ended:
            return Health(level=Level.OK, message='video file finished', values=values)
        return Health(level=Level.OK, message='publishing', values=values)

    def destroy_node(self) -> None:
        if self._capture is not None:
            self._capture.release()
        super().destroy_node()


def main() -> None:
    sys.exit(run_node(CameraNode, name='camera'))
