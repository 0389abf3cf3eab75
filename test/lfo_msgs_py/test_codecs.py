"""Standard-message codecs: values survive the trip, malformed messages are refused with the reason."""

from __future__ import annotations

import math

import pytest
from hypothesis import given
from hypothesis import strategies as st
from nav_msgs.msg import Odometry
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray

from lfo_msgs_py import codecs
from lfo_msgs_py.codecs import EncodingError
from lfo_msgs_py.values import ActivePrimitive, BoardTilt, KnobAngles, ObjectState, TiltCommand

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


def test_negative_stamps_are_refused() -> None:
    with pytest.raises(EncodingError, match='negative'):
        codecs.stamp_to_msg(-1)


def test_envelopes_travel_in_std_msgs_string() -> None:
    value = ActivePrimitive(stamp_ns=5, sequence=1, kind='guide', sub_goal={'vx': 0.1}, time_limit_s=2.0)
    msg = codecs.envelope_to_msg(value)
    assert msg.data.startswith('{"schema":"lfo/ActivePrimitive","version":2')
    assert codecs.envelope_from_msg(msg, ActivePrimitive) == value
