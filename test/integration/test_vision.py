"""The vision nodes as processes: blob_tracker in the live cell and on bad input, camera on a video file."""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np
import pytest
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


def test_the_live_cell_tracks_every_frame_close_to_ground_truth(processes: ProcessRunner, probe: GraphProbe,
                                                                tmp_path: Path) -> None:
    processes.start([executable('lfo_primitives_ros', 'cell'), maze_cell(tmp_path)], name='cell')
    probe.collect(topics.vision_topic('marble'), timeout=30)
    truth: dict[int, tuple[float, float]] = {}
    seen: dict[int, tuple[float, float]] = {}
    probe.node.create_subscription(topics.sim_object_topic('marble').msg_class(), '/sim/marble',
                                   lambda m: truth.__setitem__(codecs.stamp_from_msg(m.header.stamp),
                                                               (m.pose.pose.position.x, m.pose.pose.position.y)), 10)
    probe.node.create_subscription(topics.vision_topic('marble').msg_class(), '/vision/marble',
                                   lambda m: seen.__setitem__(codecs.stamp_from_msg(m.header.stamp),
                                                              (m.pose.pose.position.x, m.pose.pose.position.y)), 10)
    before = probe.diagnostic('blob_tracker: tracking')
    probe.spin_until(lambda: False, 8.0)
    after = probe.diagnostic('blob_tracker: tracking')
    window = f'tracker {before} -> {after}'
    received = int(after['images_received']) - int(before['images_received'])
    processed = int(after['images_processed']) - int(before['images_processed'])
    assert received > 8 * 50 and processed == received, window  # no frame left unprocessed
    skipped = {k: int(v) - int(before.get(k, 0)) for k, v in after.items() if k.startswith('skipped_')}
    assert not any(skipped.values()), skipped
    # Every camera frame (the simulator's ground truth is stamped like each image) has its estimate.
    frames = [s for s in truth if min(seen) <= s <= max(seen)]
    matched = [np.hypot(seen[s][0] - truth[s][0], seen[s][1] - truth[s][1]) for s in frames if s in seen]
    assert len(frames) > 8 * 50 and len(matched) >= len(frames) - 3, (len(frames), len(matched))
    assert float(np.sqrt(np.mean(np.square(matched)))) < 0.001
    assert after['level'] == b'\x00' and after['marble'] == 'tracked', window


def test_bad_images_are_skipped_once_per_cause_and_the_node_stays_up(processes: ProcessRunner, probe: GraphProbe) -> None:
    tracker = processes.start([executable('lfo_vision', 'blob_tracker'), '--ros-args', '--params-file',
                               CONFIG / 'maze' / 'vision.yaml', '-p', 'publish_debug_image:=true'], name='tracker')
    debug: list[Image] = []
    subscription(probe.node, topics.VISION_DEBUG_IMAGE, debug.append)
    image_pub = publisher(probe.node, topics.CAMERA_IMAGE)
    info_pub = publisher(probe.node, topics.CAMERA_INFO)
    probe.spin_until(lambda: image_pub.get_subscription_count() > 0 and info_pub.get_subscription_count() > 0, 10)
    info = calibration_to_msg(load_calibration(CONFIG / 'maze' / 'camera.yaml'), frame_id='camera_optical_frame')
    renderer = MazeRenderer(LAYOUT, CameraModel(), RenderParams(), np.random.default_rng(0))
    frame = renderer.render((0.0, 0.0), LAYOUT.start)

    def image(stamp_s: float, *, encoding: str = 'bgr8', width: int = 640, data: bytes | None = None) -> Image:
        msg = Image(height=480, width=width, encoding=encoding, step=width * 3)
        msg.header.stamp = codecs.stamp_to_msg(round(stamp_s * 1e9))
        msg.data.frombytes(frame.tobytes() if data is None else data)
        return msg

    def send(msg: Image, wait: float = 0.1) -> None:
        info.header.stamp = msg.header.stamp
        info_pub.publish(info)
        probe.spin_until(lambda: False, 0.02)
        image_pub.publish(msg)
        probe.spin_until(lambda: False, wait)

    def processed() -> int:
        return int(probe.diagnostic('blob_tracker: tracking').get('images_processed', 0))

    # Best-effort images may be lost while the link is young: repeat a good one until it is tracked.
    stamp = 0.5
    while processed() == 0:
        assert stamp < 5.0, 'no image was tracked'
        send(image(stamp), wait=0.3)
        stamp += 0.1
    before = processed()
    for msg in [image(10.0, encoding='mono8'), image(10.1, width=320), image(10.2, data=b''),
                image(10.3, data=frame.tobytes()[:1000])] * 3:
        send(msg)
    for good in (12.0, 12.1, 12.2):
        send(image(good))
    send(image(11.5))  # older than the last: out of order
    status = probe.diagnostic('blob_tracker: tracking')
    assert tracker.popen.poll() is None
    assert before + 1 <= int(status['images_processed']) <= before + 3  # only the good ones
    assert 1 <= len(debug) <= int(status['images_processed'])  # annotated images of tracked ones
    for cause in ('encoding', 'size', 'empty', 'out_of_order'):
        assert int(status[f'skipped_{cause}']) >= 1, status
    output = tracker.output()
    assert output.count("image encoding 'mono8' is not bgr8 or rgb8") == 1
    assert 'Traceback' not in output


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


