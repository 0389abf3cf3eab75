"""blob_tracker given only what has no default tracks exactly as the tracker does without ROS from the same file.

Benchmarks, tests and the experiment harness build the tracker from a parameter file with
``load_tracker_params``; a default the node declares differently from the dataclass would make the
live graph track differently from all of them with nothing in the file to show it.
"""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import pytest
import rclpy
import yaml
from rclpy.signals import SignalHandlerOptions

from lfo_vision.config import load_tracker_params
from lfo_vision.nodes.blob_tracker import BlobTrackerNode
from lfo_vision.tracker import TrackerParams

REQUIRED_ONLY = {
    'markers': [-0.1, 0.1, 0.1, 0.1, 0.1, -0.1, -0.1, -0.1],
    'marker_hsv_low': [100, 120, 100], 'marker_hsv_high': [130, 255, 255],
    'objects': ['puck'],
    'puck': {'hsv_low': [40, 100, 100], 'hsv_high': [80, 255, 255], 'radius_m': 0.005},
}


@pytest.fixture
def node(tmp_path: Path) -> Iterator[BlobTrackerNode]:
    path = tmp_path / 'vision.yaml'
    path.write_text(yaml.safe_dump({'blob_tracker': {'ros__parameters': REQUIRED_ONLY}}))
    # The node takes its parameters from the default context's arguments, as `--params-file` gives them.
    rclpy.init(args=['--ros-args', '--params-file', str(path)], signal_handler_options=SignalHandlerOptions.NO)
    try:
        tracker_node = BlobTrackerNode()
        yield tracker_node
        tracker_node.destroy_node()
    finally:
        rclpy.shutdown()


def test_the_nodes_defaults_are_the_trackers(node: BlobTrackerNode, tmp_path: Path) -> None:
    without_ros = load_tracker_params(tmp_path / 'vision.yaml')
    [puck] = without_ros.objects
    declared = {name: node.get_parameter(name).value for name in
                ('frame_id', 'calibration_period_s', 'lost_after_s', 'search_px', 'acceleration_noise', 'measurement_noise',
                 'min_visible', 'marker_max_elongation', 'marker_max_spread_error')}
    assert declared == {name: getattr(without_ros, name) for name in declared}
    assert node.get_parameter('puck.min_area_px').value == puck.min_area_px
    assert node.get_parameter('puck.max_area_px').value == puck.max_area_px
    assert without_ros.lost_after_s == TrackerParams.lost_after_s  # the file left them all to the dataclasses
