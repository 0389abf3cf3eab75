"""blob_tracker given only what has no default tracks exactly as the tracker does without ROS from the same file.

Benchmarks, tests and the experiment harness build the tracker from a parameter file with
``load_tracker_params``; a default the node declares differently from the dataclass would make the
live graph track differently from all of them with nothing in the file to show it.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import pytest
import rclpy
import yaml
from rclpy.signals import SignalHandlerOptions

from lfo_msgs_py.ros.params import ParameterError
from lfo_vision.config import load_tracker_params
from lfo_vision.nodes.blob_tracker import PARAMS, BlobTrackerNode
from lfo_vision.tracker import TrackerParams
from support.ros_graph import REPO_ROOT

REQUIRED_ONLY = {
    'markers': [-0.1, 0.1, 0.1, 0.1, 0.1, -0.1, -0.1, -0.1],
    'marker_hsv_low': [100, 120, 100], 'marker_hsv_high': [130, 255, 255],
    'objects': ['puck'],
    'puck': {'hsv_low': [40, 100, 100], 'hsv_high': [80, 255, 255], 'radius_m': 0.005},
}


def _as_parameter(value: object) -> object:
    """A dataclass default as a ROS parameter holds it: tuples of numbers are flat lists."""
    if isinstance(value, tuple):
        return [c for item in value for c in (item if isinstance(item, tuple) else (item,))]
    return value


@contextmanager
def _node_from(path: Path) -> Iterator[BlobTrackerNode]:
    # The node takes its parameters from the default context's arguments, as `--params-file` gives them.
    rclpy.init(args=['--ros-args', '--params-file', str(path)], signal_handler_options=SignalHandlerOptions.NO)
    try:
        tracker_node = BlobTrackerNode()
        yield tracker_node
        tracker_node.destroy_node()
    finally:
        rclpy.shutdown()


@pytest.fixture
def node(tmp_path: Path) -> Iterator[BlobTrackerNode]:
    path = tmp_path / 'vision.yaml'
    path.write_text(yaml.safe_dump({'blob_tracker': {'ros__parameters': REQUIRED_ONLY}}))
    with _node_from(path) as tracker_node:
        yield tracker_node


def test_the_nodes_defaults_are_the_trackers(node: BlobTrackerNode, tmp_path: Path) -> None:
    without_ros = load_tracker_params(tmp_path / 'vision.yaml')
    [puck] = without_ros.objects
    fields = {field.name for field in dataclasses.fields(TrackerParams)}
    declared = {p.name: node.get_parameter(p.name).value for p in PARAMS
                if p.name in fields and p.default not in (None, [])}  # an empty array is left unset
    assert {'impact_gate', 'marker_max_elongation', 'lost_after_s'} <= set(declared)
    assert declared == {name: _as_parameter(getattr(without_ros, name)) for name in declared}
    assert node.get_parameter('puck.min_area_px').value == puck.min_area_px
    assert node.get_parameter('puck.max_area_px').value == puck.max_area_px
    assert without_ros.lost_after_s == TrackerParams.lost_after_s  # the file left them all to the dataclasses


@pytest.mark.parametrize('cell', ['maze', 'hockey'])
def test_the_node_takes_the_shipped_files_reference_colours(cell: str) -> None:
    """As ROS reads them (a list of doubles must not hold an integer), not only as the YAML loader does."""
    path = REPO_ROOT / 'config' / cell / 'vision.yaml'
    without_ros = load_tracker_params(path)
    assert len(without_ros.reference_points) >= 24
    with _node_from(path) as tracker_node:
        assert list(tracker_node.get_parameter('reference_bgr').value) == [c for bgr in without_ros.reference_bgr for c in bgr]


def test_a_layout_the_markers_cannot_be_read_from_stops_the_node_naming_it(tmp_path: Path) -> None:
    path = tmp_path / 'vision.yaml'
    values = {key: value for key, value in REQUIRED_ONLY.items() if key != 'markers'}
    path.write_text(yaml.safe_dump({'blob_tracker': {'ros__parameters': {**values, 'layout': str(tmp_path / 'none.yaml')}}}))
    with pytest.raises(ParameterError, match=r"parameter 'layout': cannot read the markers from .*none\.yaml"):
        with _node_from(path):
            pass
