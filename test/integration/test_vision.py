"""The vision nodes as processes: blob_tracker in the live cell and on bad input, camera on a video file."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import cv2
import numpy as np
import pytest
from rcl_interfaces.srv import SetParameters
from rclpy.parameter import Parameter
from sensor_msgs.msg import Image

from lfo_msgs_py import codecs, topics
from lfo_msgs_py.ros.endpoints import publisher, subscription
from lfo_primitives_ros.maze.layout import load_layout
from lfo_sim_bridge.camera import CameraModel
from lfo_sim_bridge.maze.render import MazeRenderer, RenderParams
from lfo_vision.camera_info import calibration_to_msg, load_calibration
from support.cells import maze_cell
from support.ros_graph import REPO_ROOT, GraphProbe, ProcessRunner, executable

pytestmark = pytest.mark.integration
CONFIG = REPO_ROOT / 'config'
LAYOUT = load_layout(CONFIG / 'maze' / 'layouts' / 'serpentine.yaml')


def test_the_live_cell_tracks_every_image_it_receives_close_to_ground_truth(processes: ProcessRunner, probe: GraphProbe,
                                                                            tmp_path: Path) -> None:
    """Counted in frames, not in wall time: 300 estimates, however long a busy machine takes to make them.

    Camera images are best effort, as live images are, so one the transport drops on a busy machine
    never reaches the tracker; every image that does reach it is tracked, and each estimate matches
    the simulator's ground truth of the frame it is stamped with.
    """
    processes.start([executable('lfo_bringup', 'cell'), maze_cell(tmp_path)], name='cell')
    probe.collect(topics.vision_topic('marble'), timeout=60)
    truth: dict[int, tuple[float, float]] = {}
    seen: dict[int, tuple[float, float]] = {}
    probe.node.create_subscription(topics.sim_object_topic('marble').msg_class(), '/sim/marble',
                                   lambda m: truth.__setitem__(codecs.stamp_from_msg(m.header.stamp),
                                                               (m.pose.pose.position.x, m.pose.pose.position.y)), 100)
    probe.node.create_subscription(topics.vision_topic('marble').msg_class(), '/vision/marble',
                                   lambda m: seen.__setitem__(codecs.stamp_from_msg(m.header.stamp),
                                                              (m.pose.pose.position.x, m.pose.pose.position.y)), 100)
    before = probe.diagnostic('blob_tracker: tracking')
    assert probe.spin_until(lambda: len(seen.keys() & truth.keys()) >= 300, 180), (len(seen), len(truth))
    after = probe.diagnostic('blob_tracker: tracking')
    published = int(probe.diagnostic('maze_sim: simulation')['camera_frames'])  # read last: the latest count
    window = f'tracker {before} -> {after}'
    received = int(after['images_received']) - int(before['images_received'])
    processed = int(after['images_processed']) - int(before['images_processed'])
    assert received > 0 and processed == received, window  # no image that reached the tracker left untracked
    assert int(after['images_received']) <= published, (published, window)
    skipped = {k: int(v) - int(before.get(k, 0)) for k, v in after.items() if k.startswith('skipped_')}
    assert not any(skipped.values()), skipped
    # Each estimate is stamped with the image it came from: a camera frame the simulator has the truth of.
    span = [s for s in seen if min(truth) <= s <= max(truth)]
    assert all(s in truth for s in span), sorted(set(span) - set(truth))[:5]
    errors = [np.hypot(seen[s][0] - truth[s][0], seen[s][1] - truth[s][1]) for s in span]
    assert float(np.sqrt(np.mean(np.square(errors)))) < 0.001
    assert after['level'] == b'\x00' and after['marble'] == 'tracked', window


class _Images:
    """Rendered camera images (with their camera info) sent from the probe to a blob_tracker under test."""

    def __init__(self, probe: GraphProbe) -> None:
        self.probe = probe
        self._image_pub = publisher(probe.node, topics.CAMERA_IMAGE)
        self._info_pub = publisher(probe.node, topics.CAMERA_INFO)
        probe.spin_until(lambda: self._image_pub.get_subscription_count() > 0 and
                         self._info_pub.get_subscription_count() > 0, 10)
        self._info = calibration_to_msg(load_calibration(CONFIG / 'maze' / 'camera.yaml'), frame_id='camera_optical_frame')
        renderer = MazeRenderer(LAYOUT, CameraModel(), RenderParams(), np.random.default_rng(0))
        self.frame = renderer.render((0.0, 0.0), LAYOUT.start)
        self.tracked = 0
        """Images processed by the tracker, as its last status said."""

    def image(self, stamp_s: float, *, encoding: str = 'bgr8', width: int = 640, data: bytes | None = None) -> Image:
        msg = Image(height=480, width=width, encoding=encoding, step=width * 3)
        msg.header.stamp = codecs.stamp_to_msg(round(stamp_s * 1e9))
        msg.data.frombytes(self.frame.tobytes() if data is None else data)
        return msg

    def send(self, msg: Image, wait: float = 0.1) -> None:
        self._info.header.stamp = msg.header.stamp
        self._info_pub.publish(self._info)
        self.probe.spin_until(lambda: False, 0.02)
        self._image_pub.publish(msg)
        self.probe.spin_until(lambda: False, wait)

    def status(self) -> dict[str, Any]:
        status = self.probe.diagnostic('blob_tracker: tracking')
        self.tracked = int(status.get('images_processed', 0))
        return status

    def processed(self) -> int:
        self.status()
        return self.tracked

    def until_tracked(self, stamp: float) -> tuple[float, dict[str, Any]]:
        """Good images from ``stamp`` on until one more is tracked (best-effort images may be lost while the
        link is young); the next free stamp and the tracker's status then."""
        before = self.tracked
        for _ in range(40):
            self.send(self.image(stamp), wait=0.3)
            stamp += 0.1
            status = self.status()
            if self.tracked > before:
                return stamp, status
        raise AssertionError(f'no image was tracked: {self.status()}')


def test_bad_images_are_skipped_once_per_cause_and_the_node_stays_up(processes: ProcessRunner, probe: GraphProbe) -> None:
    tracker = processes.start([executable('lfo_vision', 'blob_tracker'), '--ros-args', '--params-file',
                               CONFIG / 'maze' / 'vision.yaml', '-p', 'publish_debug_image:=true'], name='tracker')
    debug: list[Image] = []
    subscription(probe.node, topics.VISION_DEBUG_IMAGE, debug.append)
    feed = _Images(probe)
    image, send, processed, frame = feed.image, feed.send, feed.processed, feed.frame
    feed.until_tracked(0.5)
    before = processed()
    for msg in [image(10.0, encoding='mono8'), image(10.1, width=320), image(10.2, data=b''),
                image(10.3, data=frame.tobytes()[:1000])] * 3:
        send(msg)
    for good in (12.0, 12.1, 12.2):
        send(image(good))
    send(image(11.5))  # older than the last: out of order
    status = feed.status()
    assert tracker.popen.poll() is None
    assert before + 1 <= int(status['images_processed']) <= before + 3  # only the good ones
    assert 1 <= len(debug) <= int(status['images_processed'])  # annotated images of tracked ones
    for cause in ('encoding', 'size', 'empty', 'out_of_order'):
        assert int(status[f'skipped_{cause}']) >= 1, status
    output = tracker.output()
    assert output.count("image encoding 'mono8' is not one of bgr8, rgb8, bayer_rggb8") == 1
    assert 'Traceback' not in output


def test_an_object_its_colour_range_never_finds_is_told_once_in_the_log(processes: ProcessRunner,
                                                                         probe: GraphProbe) -> None:
    """Not only "lost" on /diagnostics: a person setting up a cell reads the log, once, with what to do."""
    tracker = processes.start([executable('lfo_vision', 'blob_tracker'), '--ros-args', '--params-file',
                               CONFIG / 'maze' / 'vision.yaml', '-p', 'marble.hsv_low:=[80, 100, 100]',
                               '-p', 'marble.hsv_high:=[95, 255, 255]'], name='tracker')
    feed = _Images(probe)
    told = 'marble not found in 120 images on the surface found'
    stamp = 1.0
    while told not in tracker.output() and stamp < 100.0:  # best-effort images: some may be dropped
        feed.send(feed.image(stamp), wait=0.01)
        stamp += 0.1
    for _ in range(40):
        feed.send(feed.image(stamp), wait=0.01)
        stamp += 0.1
    assert feed.status()['marble'] == 'lost'
    output = tracker.output()
    assert output.count(told) == 1, output[-2000:]
    assert 'matches no pixel of the image' in output and 'vision_setup' in output


def test_the_debug_image_is_drawn_on_request_and_only_while_someone_looks(processes: ProcessRunner,
                                                                            probe: GraphProbe) -> None:
    processes.start([executable('lfo_vision', 'blob_tracker'), '--ros-args', '--params-file',
                     CONFIG / 'maze' / 'vision.yaml'], name='tracker')
    debug: list[Image] = []
    watching = subscription(probe.node, topics.VISION_DEBUG_IMAGE, debug.append)
    feed = _Images(probe)
    set_parameters = probe.node.create_client(SetParameters, '/blob_tracker/set_parameters')
    assert set_parameters.wait_for_service(timeout_sec=10)

    def switch(on: bool) -> None:
        future = set_parameters.call_async(SetParameters.Request(
            parameters=[Parameter('publish_debug_image', value=on).to_parameter_msg()]))
        assert probe.spin_until(future.done, 10) and future.result().results[0].successful

    stamp, _ = feed.until_tracked(0.5)
    stamp, status = feed.until_tracked(stamp)
    assert debug == [] and status['debug_images_published'] == '0', 'off by default'

    switch(True)  # while the node runs, as `ros2 param set /blob_tracker publish_debug_image true` does
    while not debug:
        assert stamp < 60.0, 'switched on, no debug image came'
        stamp, _ = feed.until_tracked(stamp)
    assert debug[-1].encoding == 'bgr8' and (debug[-1].width, debug[-1].height) == (640, 480)

    def stops_drawing(stamp: float) -> float:
        """Track images until three in a row were drawn for nobody's eyes (drawn counts the tracker's work)."""
        quiet, drawn = 0, -1
        while quiet < 3:
            assert stamp < 120.0, f'the tracker kept drawing: {feed.status()}'
            stamp, status = feed.until_tracked(stamp)
            quiet = quiet + 1 if int(status['debug_images_published']) == drawn else 0
            drawn = int(status['debug_images_published'])
        return stamp

    probe.node.destroy_subscription(watching)  # nobody looks: nothing is drawn
    stamp = stops_drawing(stamp)
    switch(False)
    debug.clear()
    subscription(probe.node, topics.VISION_DEBUG_IMAGE, debug.append)
    assert probe.spin_until(lambda: probe.node.count_publishers(topics.VISION_DEBUG_IMAGE.name) == 1, 10)
    stops_drawing(stamp)
    assert debug == [], 'switched off, it stays off while someone looks'


def test_the_camera_node_publishes_a_video_file_with_its_calibration(processes: ProcessRunner, probe: GraphProbe,
                                                                    tmp_path: Path) -> None:
    video = tmp_path / 'maze.avi'
    writer = cv2.VideoWriter(str(video), cv2.VideoWriter_fourcc(*'MJPG'), 30.0, (640, 480))
    renderer = MazeRenderer(LAYOUT, CameraModel(), RenderParams(), np.random.default_rng(0))
    for i in range(45):
        writer.write(renderer.render((0.0, 0.0), (-0.1 + i * 0.004, 0.1029)))
    writer.release()
    looping = processes.start([executable('lfo_vision', 'camera'), '--ros-args', '-p', f'device:={video}',
                               '-p', 'loop:=true'], name='looping')
    images = probe.collect(topics.CAMERA_IMAGE, count=60, timeout=20)  # more than the file holds
    [info] = probe.collect(topics.CAMERA_INFO, timeout=5)
    assert {(i.width, i.height, i.encoding) for i in images} == {(640, 480, 'bgr8')}
    assert list(info.k) == [800.0, 0.0, 319.5, 0.0, 800.0, 239.5, 0.0, 0.0, 1.0]
    assert info.header.frame_id == images[0].header.frame_id == 'camera_optical_frame'
    looping.signal(2)
    once = processes.start([executable('lfo_vision', 'camera'), '--ros-args', '-p', f'device:={video}'], name='once')
    once.wait_for_output('end of', timeout=20)
    assert f'end of {video}: 45 frames published' in once.output()


def test_a_camera_that_cannot_be_opened_is_an_error(processes: ProcessRunner) -> None:
    code, output = processes.run([executable('lfo_vision', 'camera'), '--ros-args', '-p', 'device:=/dev/no_camera'],
                                 name='camera')
    assert code == 2 and "parameter 'device': cannot open '/dev/no_camera'" in output


