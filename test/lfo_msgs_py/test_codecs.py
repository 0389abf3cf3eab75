"""Standard-message codecs: values survive the trip, malformed messages are refused with the reason."""

from __future__ import annotations

import math

import pytest
from hypothesis import given
from hypothesis import strategies as st
from nav_msgs.msg import Odometry
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray
from trajectory_msgs.msg import MultiDOFJointTrajectory
from visualization_msgs.msg import Marker

from lfo_msgs_py import codecs
from lfo_msgs_py.codecs import EncodingError
from lfo_msgs_py.shapes import Shape, ShapeKind, arrow, box, cylinder, line_strip, sphere, text
from lfo_msgs_py.values import ActivePrimitive, BoardTilt, KnobAngles, ObjectState, PaddlePoint, PaddleTrajectory, TiltCommand

finite = st.floats(allow_nan=False, allow_infinity=False)
stamps = st.integers(min_value=0, max_value=2**31 * 10**9 - 1)
blocks = st.tuples(finite, finite, finite, finite)

object_states = st.builds(
    ObjectState, stamp_ns=stamps, frame_id=st.sampled_from(['board', 'table']),
    object_name=st.sampled_from(['marble', 'puck', 'paddle_robot']), x=finite, y=finite, vx=finite, vy=finite,
    position_covariance=blocks, velocity_covariance=blocks,
)


@given(object_states)
def test_object_state_round_trips_through_odometry(state: ObjectState) -> None:
    assert codecs.object_state_from_msg(codecs.object_state_to_msg(state)) == state


@given(st.builds(BoardTilt, stamp_ns=stamps, x=finite, y=finite, vx=finite, vy=finite))
def test_board_tilt_round_trips_through_joint_state(tilt: BoardTilt) -> None:
    msg = codecs.board_tilt_to_msg(tilt)
    assert list(msg.name) == ['board_tilt_x', 'board_tilt_y']
    assert codecs.board_tilt_from_msg(msg) == tilt


@given(st.builds(KnobAngles, stamp_ns=stamps, x=finite, y=finite))
def test_knobs_round_trip_through_joint_state(knobs: KnobAngles) -> None:
    assert codecs.knobs_from_msg(codecs.knobs_to_msg(knobs)) == knobs


@given(st.builds(TiltCommand, x=finite, y=finite))
def test_tilt_command_round_trips_through_float64_multi_array(command: TiltCommand) -> None:
    assert codecs.tilt_command_from_msg(codecs.tilt_command_to_msg(command)) == command


@given(stamps)
def test_stamps_round_trip(stamp_ns: int) -> None:
    assert codecs.stamp_from_msg(codecs.stamp_to_msg(stamp_ns)) == stamp_ns


def test_odometry_carries_planar_state_where_tools_expect_it() -> None:
    state = ObjectState(stamp_ns=1_500_000_000, frame_id='board', object_name='marble', x=0.1, y=-0.05,
                        vx=0.2, vy=0.0, position_covariance=(1e-6, 0.0, 0.0, 2e-6))
    msg = codecs.object_state_to_msg(state)
    assert (msg.header.stamp.sec, msg.header.stamp.nanosec) == (1, 500_000_000)
    assert (msg.header.frame_id, msg.child_frame_id) == ('board', 'marble')
    assert msg.pose.pose.orientation.w == 1.0
    assert msg.pose.covariance[0] == 1e-6 and msg.pose.covariance[7] == 2e-6
    assert msg.pose.covariance[14] == msg.pose.covariance[35] == 1e6  # z and yaw: not observed


def test_joint_order_in_the_message_does_not_matter() -> None:
    msg = JointState(name=['board_tilt_y', 'board_tilt_x'], position=[0.02, 0.01], velocity=[0.2, 0.1])
    assert codecs.board_tilt_from_msg(msg) == BoardTilt(stamp_ns=0, x=0.01, y=0.02, vx=0.1, vy=0.2)


@pytest.mark.parametrize(
    ('msg', 'reason'),
    [
        (JointState(name=['board_tilt_x'], position=[0.0], velocity=[0.0]), "lacks joint(s) ['board_tilt_y']"),
        (JointState(name=['board_tilt_x', 'board_tilt_y'], position=[0.0], velocity=[0.0, 0.0]), '2 names but 1 positions'),
        (JointState(name=['board_tilt_x', 'board_tilt_y'], position=[0.0, 0.0], velocity=[0.0]), '2 names but 1 velocities'),
        (JointState(name=['board_tilt_x', 'board_tilt_y'], position=[0.0, 0.0]), 'carries no velocities'),
        (JointState(name=['board_tilt_x', 'board_tilt_x'], position=[0.0, 0.0], velocity=[0.0, 0.0]), 'not unique'),
        (JointState(name=['board_tilt_x', 'board_tilt_y'], position=[math.nan, 0.0], velocity=[0.0, 0.0]), 'finite'),
        (JointState(name=['board_tilt_x', 'board_tilt_y'], position=[0.0, 0.0], velocity=[math.inf, 0.0]), 'finite'),
    ],
)
def test_malformed_board_joint_states_are_refused(msg: JointState, reason: str) -> None:
    with pytest.raises(EncodingError) as error:
        codecs.board_tilt_from_msg(msg)
    assert reason in str(error.value)


@pytest.mark.parametrize(
    ('data', 'reason'),
    [([], 'got 0'), ([0.1], 'got 1'), ([0.1, 0.2, 0.3], 'got 3'), ([math.nan, 0.0], 'finite'), ([0.0, -math.inf], 'finite')],
)
def test_malformed_tilt_commands_are_refused(data: list[float], reason: str) -> None:
    with pytest.raises(EncodingError, match=reason):
        codecs.tilt_command_from_msg(Float64MultiArray(data=data))


def test_odometry_without_frames_or_with_nan_is_refused() -> None:
    state = ObjectState(stamp_ns=0, frame_id='board', object_name='marble', x=0.0, y=0.0, vx=0.0, vy=0.0)
    msg = codecs.object_state_to_msg(state)
    msg.twist.twist.linear.x = math.nan
    with pytest.raises(EncodingError, match="Odometry of 'marble' contains nan"):
        codecs.object_state_from_msg(msg)
    with pytest.raises(EncodingError, match='frame_id'):
        codecs.object_state_from_msg(Odometry())


paddle_points = st.builds(PaddlePoint, time_s=st.integers(0, 10**10).map(lambda ns: ns / 1e9), x=finite, y=finite,
                          vx=finite, vy=finite)


@given(stamps, st.lists(paddle_points, min_size=1, max_size=5))
def test_paddle_trajectories_round_trip_through_multi_dof_joint_trajectory(stamp_ns: int, points: list[PaddlePoint]) -> None:
    ordered = tuple(sorted(points, key=lambda point: point.time_s))
    trajectory = PaddleTrajectory(stamp_ns=stamp_ns, frame_id='table', points=ordered)
    msg = codecs.paddle_trajectory_to_msg(trajectory)
    assert list(msg.joint_names) == ['paddle']
    assert codecs.paddle_trajectory_from_msg(msg) == trajectory


def _trajectory(*points: PaddlePoint) -> MultiDOFJointTrajectory:
    return codecs.paddle_trajectory_to_msg(PaddleTrajectory(stamp_ns=0, frame_id='table', points=points))


def test_malformed_paddle_trajectories_are_refused() -> None:
    at = PaddlePoint(time_s=0.1, x=-0.8, y=0.0)
    wrong_joint = _trajectory(at)
    wrong_joint.joint_names = ['r_elbow']
    no_frame = _trajectory(at)
    no_frame.header.frame_id = ''
    backwards = _trajectory(at, PaddlePoint(time_s=0.05, x=-0.8, y=0.0))
    no_transform = _trajectory(at)
    no_transform.points[0].transforms = []
    for msg, reason in ((wrong_joint, "one joint 'paddle'"), (no_frame, 'frame_id'), (_trajectory(), 'at least one point'),
                        (_trajectory(PaddlePoint(time_s=0.1, x=math.nan, y=0.0)), 'finite'),
                        (backwards, 'earlier than the last'), (no_transform, '0 transform')):
        with pytest.raises(EncodingError, match=reason):
            codecs.paddle_trajectory_from_msg(msg)


def test_negative_stamps_are_refused() -> None:
    with pytest.raises(EncodingError, match='negative'):
        codecs.stamp_to_msg(-1)


def test_envelopes_travel_in_std_msgs_string() -> None:
    value = ActivePrimitive(stamp_ns=5, sequence=1, kind='guide', sub_goal={'vx': 0.1}, time_limit_s=2.0)
    msg = codecs.envelope_to_msg(value)
    assert msg.data.startswith('{"schema":"lfo/ActivePrimitive","version":2')
    assert codecs.envelope_from_msg(msg, ActivePrimitive) == value


coordinates = st.floats(min_value=-10.0, max_value=10.0)
points3 = st.tuples(coordinates, coordinates, coordinates)
lengths = st.floats(min_value=1e-4, max_value=1.0)
colours = st.tuples(*[st.floats(min_value=0.0, max_value=1.0)] * 4)
groups = st.sampled_from(['walls', 'holes', 'marble', 'primitive'])
any_shape = st.one_of(
    st.builds(box, groups, points3, st.tuples(lengths, lengths, lengths), colours,
              yaw=st.floats(min_value=-math.pi, max_value=math.pi)),
    st.builds(cylinder, groups, points3, lengths, lengths, colours),
    st.builds(sphere, groups, points3, lengths, colours),
    st.builds(line_strip, groups, st.lists(points3, min_size=2, max_size=5).map(tuple), lengths, colours),
    st.builds(lambda group, ends, shaft, rgba: arrow(group, *ends, shaft, rgba), groups,
              st.tuples(points3, points3).filter(lambda ends: ends[0] != ends[1]), lengths, colours),
    st.builds(text, groups, points3, st.text(st.characters(min_codepoint=32, max_codepoint=126), min_size=1), lengths,
              colours),
)
_SHAPE_KINDS = {Marker.CUBE: ShapeKind.BOX, Marker.CYLINDER: ShapeKind.CYLINDER, Marker.SPHERE: ShapeKind.SPHERE,
                Marker.LINE_STRIP: ShapeKind.LINE_STRIP, Marker.ARROW: ShapeKind.ARROW,
                Marker.TEXT_VIEW_FACING: ShapeKind.TEXT}


def _drawn(marker: Marker) -> Shape:
    """The shape a viewer draws from a marker, read back the way RViz reads its fields."""
    p, q, s, c = marker.pose.position, marker.pose.orientation, marker.scale, marker.color
    assert (q.x, q.y) == (0.0, 0.0)
    return Shape(group=marker.ns, kind=_SHAPE_KINDS[marker.type], position=(p.x, p.y, p.z),
                 yaw=2 * math.atan2(q.z, q.w), size=(s.x, s.y, s.z), rgba=(c.r, c.g, c.b, c.a),
                 points=tuple((pt.x, pt.y, pt.z) for pt in marker.points), text=marker.text)


@given(st.lists(any_shape, max_size=12), stamps)
def test_shapes_survive_the_trip_through_a_marker_array(shapes: list[Shape], stamp_ns: int) -> None:
    array = codecs.shapes_to_marker_array(shapes, frame_id='board', stamp_ns=stamp_ns)
    clear, *markers = array.markers
    assert clear.action == Marker.DELETEALL and clear.header.frame_id == 'board'
    assert all(m.action == Marker.ADD and m.frame_locked and m.header.frame_id == 'board' for m in markers)
    assert {codecs.stamp_from_msg(m.header.stamp) for m in array.markers} == {stamp_ns}
    drawn = [_drawn(m) for m in markers]
    assert [(d.group, d.kind, d.size, d.rgba, d.points, d.text) for d in drawn] == \
        [(s.group, s.kind, s.size, s.rgba, s.points, s.text) for s in shapes]
    for d, s in zip(drawn, shapes, strict=True):
        assert d.position == s.position and d.yaw == pytest.approx(s.yaw, abs=1e-12)
    assert len({(m.ns, m.id) for m in markers}) == len(markers), 'two markers of one namespace share an id'


def test_markers_are_numbered_within_their_namespace_and_fill_the_fields_viewers_read() -> None:
    brown, black = (0.55, 0.35, 0.17, 1.0), (0.0, 0.0, 0.0, 1.0)
    shapes = [box('walls', (0.0, 0.1125, 0.005), (0.276, 0.006, 0.01), brown),
              cylinder('holes', (-0.085, 0.068, 0.0003), 0.015, 0.0006, black),
              box('walls', (0.0, -0.1125, 0.005), (0.276, 0.006, 0.01), brown, yaw=math.pi / 2),
              arrow('primitive', (0.0, 0.0, 0.0), (0.03, 0.0, 0.0), 0.0015, black),
              text('primitive', (0.0, 0.0, 0.02), 'guide #3', 0.008, black)]
    markers = codecs.shapes_to_marker_array(shapes, frame_id='board', stamp_ns=1_500_000_000).markers[1:]
    assert [(m.ns, m.id, m.type) for m in markers] == [
        ('walls', 0, Marker.CUBE), ('holes', 0, Marker.CYLINDER), ('walls', 1, Marker.CUBE),
        ('primitive', 0, Marker.ARROW), ('primitive', 1, Marker.TEXT_VIEW_FACING)]
    wall = markers[0]
    assert (wall.scale.x, wall.scale.y, wall.scale.z) == (0.276, 0.006, 0.01)
    assert (wall.pose.position.y, wall.pose.orientation.w) == (0.1125, 1.0)
    assert markers[2].pose.orientation.z == pytest.approx(math.sqrt(0.5))
    assert [(p.x, p.y) for p in markers[3].points] == [(0.0, 0.0), (0.03, 0.0)]
    assert (markers[3].scale.x, markers[3].scale.y, markers[3].scale.z) == pytest.approx((0.0015, 0.003, 0.0045))
    assert markers[4].text == 'guide #3' and markers[4].scale.z == 0.008
    assert (markers[0].lifetime.sec, markers[0].lifetime.nanosec) == (0, 0)  # kept until the next array replaces it


def test_an_empty_picture_still_clears_what_was_drawn_and_markers_need_a_frame() -> None:
    [clear] = codecs.shapes_to_marker_array([], frame_id='board', stamp_ns=0).markers
    assert clear.action == Marker.DELETEALL
    with pytest.raises(EncodingError, match='frame_id'):
        codecs.shapes_to_marker_array([], frame_id='', stamp_ns=0)
