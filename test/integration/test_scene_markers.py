"""scene_markers as a process: RViz gets the layout late, the marble and the agent's intent live, a bag the layout."""

from __future__ import annotations

import math
import signal
from pathlib import Path

import pytest
from nav_msgs.msg import Odometry
from rclpy.serialization import deserialize_message
from visualization_msgs.msg import Marker, MarkerArray

from lfo_msgs_py import codecs, frames, topics
from lfo_msgs_py.ros.endpoints import publisher, subscription
from lfo_msgs_py.values import ActivePrimitive, ObjectState
from lfo_primitives_ros.bags.store import open_bag, read_messages
from support.primitives import LAYOUT
from support.ros_graph import GraphProbe, ProcessRunner, executable

pytestmark = pytest.mark.integration
SCENE = executable('lfo_primitives_ros', 'scene_markers')
RECORD = executable('lfo_primitives_ros', 'bag_record')


def _in(array: MarkerArray, ns: str) -> list[Marker]:
    return [m for m in array.markers if m.ns == ns and m.action == Marker.ADD]


def _matches_the_layout(array: MarkerArray) -> None:
    assert array.markers[0].action == Marker.DELETEALL
    assert {m.header.frame_id for m in array.markers} == {frames.BOARD}
    walls = _in(array, 'walls')
    assert [m.type for m in walls] == [Marker.CUBE] * len(LAYOUT.walls)
    footprints = [(m.pose.position.x - m.scale.x / 2, m.pose.position.y - m.scale.y / 2,
                   m.pose.position.x + m.scale.x / 2, m.pose.position.y + m.scale.y / 2) for m in walls]
    for wall, footprint in zip(LAYOUT.walls, footprints, strict=True):
        assert footprint == pytest.approx((wall.x_min, wall.y_min, wall.x_max, wall.y_max), abs=1e-9)
    holes = _in(array, 'holes')
    assert [(m.type, m.pose.position.x, m.pose.position.y, m.scale.x) for m in holes] == \
        [(Marker.CYLINDER, h.x, h.y, 2 * h.radius) for h in LAYOUT.holes]
    [goal] = _in(array, 'goal')
    assert (goal.pose.position.x, goal.pose.position.y, goal.scale.x) == (LAYOUT.goal.x, LAYOUT.goal.y, 2 * LAYOUT.goal.radius)
    [path] = _in(array, 'path')
    assert [(p.x, p.y) for p in path.points] == list(LAYOUT.path.points)
    [board] = _in(array, 'board')
    assert (board.scale.x, board.scale.y) == (LAYOUT.width, LAYOUT.height)


def _marble(stamp_s: float, x: float, y: float, vx: float) -> Odometry:
    return codecs.object_state_to_msg(ObjectState(stamp_ns=round(stamp_s * 1e9), frame_id=frames.BOARD,
                                                  object_name='marble', x=x, y=y, vx=vx, vy=0.0))


def test_a_late_viewer_gets_the_layout_then_the_marble_and_the_active_primitive(
        processes: ProcessRunner, probe: GraphProbe) -> None:
    node = processes.start([SCENE, '--ros-args', '-p', 'object_timeout_s:=0.3'], name='scene_markers')
    node.wait_for_output('scene shapes on /scene/markers')
    [scene] = probe.collect(topics.SCENE_MARKERS, timeout=20)  # published before the probe subscribed
    _matches_the_layout(scene)

    arrays: list[MarkerArray] = []
    subscription(probe.node, topics.SCENE_AGENT_MARKERS, arrays.append)
    marble = publisher(probe.node, topics.vision_topic('marble'))
    active = publisher(probe.node, topics.PRIMITIVE_ACTIVE)
    assert probe.spin_until(lambda: marble.get_subscription_count() > 0 and active.get_subscription_count() > 0, 20)
    guide = ActivePrimitive(stamp_ns=1, sequence=5, kind='guide', state=(-0.05, 0.0, 0.03, 0.0, 0.0, 0.0),
                            sub_goal={'x': 0.05, 'y': 0.0, 'vx': 0.03, 'vy': 0.0, 'via_x': 0.0, 'via_y': 0.01})
    active.publish(codecs.envelope_to_msg(guide))

    def drawn(ns: str, kind: int) -> list[Marker]:
        return [m for m in _in(arrays[-1], ns) if m.type == kind] if arrays else []

    sent = 0
    while not (drawn('marble', Marker.SPHERE) and drawn('primitive', Marker.TEXT_VIEW_FACING)):
        assert sent < 600, f'{len(arrays)} agent arrays for {sent} marble states; last: {arrays[-1:]}'
        marble.publish(_marble(sent / 60, -0.05 + 0.0005 * sent, 0.0, 0.03))
        sent += 1
        probe.spin_until(lambda: False, 1 / 60)
    [ball] = drawn('marble', Marker.SPHERE)
    assert ball.pose.position.y == 0.0 and -0.05 <= ball.pose.position.x <= -0.05 + 0.0005 * sent
    assert ball.scale.x == pytest.approx(2 * LAYOUT.marble_radius)
    [label] = drawn('primitive', Marker.TEXT_VIEW_FACING)
    [target] = drawn('primitive', Marker.CYLINDER)
    [way] = drawn('primitive', Marker.LINE_STRIP)
    assert label.text == 'guide #5' and (target.pose.position.x, target.pose.position.y) == (0.05, 0.0)
    assert [(p.x, p.y) for p in way.points] == [(-0.05, 0.0), (0.0, 0.01), (0.05, 0.0)]
    assert arrays[-1].markers[0].action == Marker.DELETEALL  # each array is the whole picture
    # A change is a decision, a marble state, or a marble state timing out (a busy machine may stall past
    # object_timeout_s between two states): never more arrays than that; nothing is resent unchanged (below).
    assert len(arrays) <= 2 * sent + 1, 'more arrays than changes'

    # Idle, and the marble no longer seen: the picture empties, and stays so without being resent.
    active.publish(codecs.envelope_to_msg(ActivePrimitive(stamp_ns=2, sequence=6, kind='')))
    assert probe.spin_until(lambda: len(arrays[-1].markers) == 1, 20), arrays[-1]
    count = len(arrays)
    probe.spin_until(lambda: False, 1.0)
    assert len(arrays) == count, 'an unchanged picture was published again'

    bad = _marble(99.0, 0.0, 0.0, 0.0)
    bad.pose.pose.position.x = math.nan
    marble.publish(bad)
    assert probe.spin_until(lambda: probe.diagnostic('scene_markers: markers')['rejected_messages'] == '1', 20)
    assert node.popen.poll() is None and 'Traceback' not in node.output()


def test_a_recording_of_the_scene_topic_carries_the_layout(processes: ProcessRunner, probe: GraphProbe,
                                                           tmp_path: Path) -> None:
    bag = tmp_path / 'demo'
    recorder = processes.start([RECORD, '--ros-args', '-p', f'output:={bag}', '-p', "topics:=['/scene/markers']"],
                               name='record')
    recorder.wait_for_output('recording /scene/markers')
    processes.start([SCENE], name='scene_markers')
    # Once the recorder is matched the latched array is on its way to it (reliable): a moment to take it.
    assert probe.spin_until(lambda: probe.diagnostic('scene_markers: markers', timeout=20)['scene_readers'] == '1', 30)
    probe.spin_until(lambda: False, 0.5)
    recorder.signal(signal.SIGINT)
    assert recorder.wait(10) == 0, recorder.output()
    [message] = list(read_messages(open_bag(bag), topics=['/scene/markers']))
    assert message.msg_type == 'visualization_msgs/msg/MarkerArray'
    _matches_the_layout(deserialize_message(message.data, MarkerArray))


@pytest.mark.parametrize(('arguments', 'reason'), [
    (['-p', 'task:=pinball'], "parameter 'task': 'pinball' is not one of hockey, maze"),
    (['-p', 'layout:=/no/such/layout.yaml'], "parameter 'layout': cannot read layout /no/such/layout.yaml"),
])
def test_a_bad_task_or_layout_stops_it_naming_the_parameter(processes: ProcessRunner, arguments: list[str],
                                                            reason: str) -> None:
    code, output = processes.run([SCENE, '--ros-args', *arguments], name='scene_markers')
    assert code == 2 and reason in output and 'Traceback' not in output
