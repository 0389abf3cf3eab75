"""Conversions between the typed values of :mod:`lfo_msgs_py.values` (and :mod:`lfo_msgs_py.shapes`) and standard ROS messages.

Encoders are cheap and trust their input (they run in 60-200 Hz loops on values our own cores
made). Decoders are the graph's input boundary: a message from another process, a bag or another
team's node is checked, and one that does not carry a valid value raises :class:`EncodingError`
with the reason, so the receiving node can log it and keep its last safe state.

Importing this module loads message classes but never rclpy.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import TypeVar

from builtin_interfaces.msg import Duration, Time
from geometry_msgs.msg import Point, Transform, Twist
from nav_msgs.msg import Odometry
from sensor_msgs.msg import JointState
from std_msgs.msg import ColorRGBA, Float64MultiArray, MultiArrayDimension, String
from trajectory_msgs.msg import MultiDOFJointTrajectory, MultiDOFJointTrajectoryPoint
from visualization_msgs.msg import Marker, MarkerArray

from lfo_msgs_py import envelope, frames
from lfo_msgs_py.envelope import EncodingError, Envelope
from lfo_msgs_py.shapes import Shape, ShapeKind
from lfo_msgs_py.values import BoardTilt, KnobAngles, ObjectState, PaddlePoint, PaddleTrajectory, TiltCommand

__all__ = [
    'EncodingError',
    'board_tilt_from_msg',
    'board_tilt_to_msg',
    'envelope_from_msg',
    'envelope_to_msg',
    'knobs_from_msg',
    'knobs_to_msg',
    'object_state_from_msg',
    'object_state_to_msg',
    'paddle_trajectory_from_msg',
    'paddle_trajectory_to_msg',
    'shapes_to_marker_array',
    'stamp_from_msg',
    'stamp_to_msg',
    'tilt_command_from_msg',
    'tilt_command_to_msg',
]

_NS_PER_S = 1_000_000_000
_UNOBSERVED_VARIANCE = 1.0e6
"""Variance written for Odometry dimensions a planar object does not have (z, roll, pitch, yaw)."""

E = TypeVar('E', bound=Envelope)


def stamp_to_msg(stamp_ns: int) -> Time:
    """A builtin_interfaces/Time for a non-negative time in nanoseconds."""
    if stamp_ns < 0:
        raise EncodingError(f'stamp {stamp_ns} ns is negative')
    return Time(sec=stamp_ns // _NS_PER_S, nanosec=stamp_ns % _NS_PER_S)


def stamp_from_msg(stamp: Time) -> int:
    """Nanoseconds of a builtin_interfaces/Time."""
    if not 0 <= stamp.nanosec < _NS_PER_S:
        raise EncodingError(f'stamp nanosec {stamp.nanosec} is outside [0, 1e9)')
    return int(stamp.sec * _NS_PER_S + stamp.nanosec)


def _finite(values: Sequence[float], what: str) -> None:
    for value in values:
        if not math.isfinite(value):
            raise EncodingError(f'{what} contains {value!r}; every value must be finite')


def _planar_covariance(block: Sequence[float]) -> list[float]:
    """A 6x6 Odometry covariance whose x-y block is ``block`` (2x2 row-major)."""
    covariance = [0.0] * 36
    covariance[0], covariance[1], covariance[6], covariance[7] = block
    for i in (14, 21, 28, 35):
        covariance[i] = _UNOBSERVED_VARIANCE
    return covariance


def _planar_block(covariance: Sequence[float]) -> tuple[float, float, float, float]:
    return (covariance[0], covariance[1], covariance[6], covariance[7])


def object_state_to_msg(state: ObjectState) -> Odometry:
    """nav_msgs/Odometry: ``header.frame_id`` the surface frame, ``child_frame_id`` the object."""
    msg = Odometry()
    msg.header.stamp = stamp_to_msg(state.stamp_ns)
    msg.header.frame_id = state.frame_id
    msg.child_frame_id = state.object_name
    msg.pose.pose.position.x = state.x
    msg.pose.pose.position.y = state.y
    msg.pose.covariance = _planar_covariance(state.position_covariance)
    msg.twist.twist.linear.x = state.vx
    msg.twist.twist.linear.y = state.vy
    msg.twist.covariance = _planar_covariance(state.velocity_covariance)
    return msg


def object_state_from_msg(msg: Odometry) -> ObjectState:
    """The object state in an Odometry; rejects a missing frame or object and non-finite values."""
    if not msg.header.frame_id or not msg.child_frame_id:
        raise EncodingError('Odometry needs header.frame_id (surface frame) and child_frame_id (object)')
    position, velocity = msg.pose.pose.position, msg.twist.twist.linear
    state = ObjectState(
        stamp_ns=stamp_from_msg(msg.header.stamp),
        frame_id=msg.header.frame_id,
        object_name=msg.child_frame_id,
        x=position.x,
        y=position.y,
        vx=velocity.x,
        vy=velocity.y,
        position_covariance=_planar_block(msg.pose.covariance),
        velocity_covariance=_planar_block(msg.twist.covariance),
    )
    _finite(
        (state.x, state.y, state.vx, state.vy, *state.position_covariance, *state.velocity_covariance),
        f'Odometry of {state.object_name!r}',
    )
    return state


PADDLE_JOINT = 'paddle'
"""The one joint of a paddle trajectory: the paddle frame's origin on the table."""


def paddle_trajectory_to_msg(trajectory: PaddleTrajectory) -> MultiDOFJointTrajectory:
    """trajectory_msgs/MultiDOFJointTrajectory of joint ``paddle``: per point one transform (z 0: on the
    surface, no rotation: flat) and one twist (linear x, y), ``time_from_start`` from the header stamp."""
    msg = MultiDOFJointTrajectory()
    msg.header.stamp = stamp_to_msg(trajectory.stamp_ns)
    msg.header.frame_id = trajectory.frame_id
    msg.joint_names = [PADDLE_JOINT]
    for point in trajectory.points:
        transform, twist = Transform(), Twist()
        transform.translation.x, transform.translation.y = point.x, point.y
        twist.linear.x, twist.linear.y = point.vx, point.vy
        ns = round(point.time_s * _NS_PER_S)
        msg.points.append(MultiDOFJointTrajectoryPoint(transforms=[transform], velocities=[twist],
                                                       time_from_start=Duration(sec=ns // _NS_PER_S, nanosec=ns % _NS_PER_S)))
    return msg


def paddle_trajectory_from_msg(msg: MultiDOFJointTrajectory) -> PaddleTrajectory:
    """The paddle points of a trajectory; rejects another joint, a missing frame, points without exactly one
    transform, more than one velocity, non-finite values, negative or decreasing times, and no points at all."""
    if list(msg.joint_names) != [PADDLE_JOINT]:
        raise EncodingError(f'a paddle trajectory has the one joint {PADDLE_JOINT!r}, not {list(msg.joint_names)}')
    if not msg.header.frame_id:
        raise EncodingError('a paddle trajectory needs header.frame_id (the table frame)')
    if not msg.points:
        raise EncodingError('a paddle trajectory needs at least one point')
    points, last_s = [], -1.0
    for i, point in enumerate(msg.points):
        if len(point.transforms) != 1 or len(point.velocities) > 1:
            raise EncodingError(f'paddle trajectory point {i} has {len(point.transforms)} transform(s) and '
                                f'{len(point.velocities)} velocit(ies): one transform, at most one velocity')
        if not 0 <= point.time_from_start.nanosec < _NS_PER_S:
            raise EncodingError(f'paddle trajectory point {i}: time_from_start nanosec outside [0, 1e9)')
        time_s = (point.time_from_start.sec * _NS_PER_S + point.time_from_start.nanosec) / _NS_PER_S
        if time_s < 0.0 or time_s < last_s:
            raise EncodingError(f'paddle trajectory point {i}: time_from_start {time_s} s is negative or earlier than the last')
        last_s = time_s
        position = point.transforms[0].translation
        velocity = point.velocities[0].linear if point.velocities else None
        vx, vy = (velocity.x, velocity.y) if velocity is not None else (0.0, 0.0)
        _finite((position.x, position.y, vx, vy), f'paddle trajectory point {i}')
        points.append(PaddlePoint(time_s=time_s, x=position.x, y=position.y, vx=vx, vy=vy))
    return PaddleTrajectory(stamp_ns=stamp_from_msg(msg.header.stamp), frame_id=msg.header.frame_id, points=tuple(points))


def _joint_state(stamp_ns: int, names: tuple[str, str], position: Sequence[float], velocity: Sequence[float]) -> JointState:
    msg = JointState()
    msg.header.stamp = stamp_to_msg(stamp_ns)
    msg.name = list(names)
    msg.position = list(position)
    msg.velocity = list(velocity)
    return msg


def _joints(msg: JointState, names: tuple[str, str], *, with_velocity: bool) -> tuple[list[float], list[float]]:
    """Positions and velocities of ``names`` in a JointState, in that order whatever the message's."""
    if len(set(msg.name)) != len(msg.name):
        raise EncodingError(f'JointState names {list(msg.name)} are not unique')
    if len(msg.position) != len(msg.name):
        raise EncodingError(f'JointState has {len(msg.name)} names but {len(msg.position)} positions')
    if msg.velocity and len(msg.velocity) != len(msg.name):
        raise EncodingError(f'JointState has {len(msg.name)} names but {len(msg.velocity)} velocities')
    if with_velocity and not msg.velocity:
        raise EncodingError(f'JointState of {list(names)} carries no velocities')
    index = {name: i for i, name in enumerate(msg.name)}
    missing = [name for name in names if name not in index]
    if missing:
        raise EncodingError(f'JointState lacks joint(s) {missing} (it has {list(msg.name)})')
    position = [msg.position[index[name]] for name in names]
    velocity = [msg.velocity[index[name]] for name in names] if with_velocity else []
    _finite(position + velocity, f'JointState of {list(names)}')
    return position, velocity


def board_tilt_to_msg(tilt: BoardTilt) -> JointState:
    """sensor_msgs/JointState with joints ``board_tilt_x``, ``board_tilt_y``."""
    return _joint_state(tilt.stamp_ns, frames.BOARD_TILT_JOINTS, (tilt.x, tilt.y), (tilt.vx, tilt.vy))


def board_tilt_from_msg(msg: JointState) -> BoardTilt:
    """The board tilt in a JointState that names both tilt joints, with their velocities."""
    (x, y), (vx, vy) = _joints(msg, frames.BOARD_TILT_JOINTS, with_velocity=True)
    return BoardTilt(stamp_ns=stamp_from_msg(msg.header.stamp), x=x, y=y, vx=vx, vy=vy)


def knobs_to_msg(knobs: KnobAngles) -> JointState:
    """sensor_msgs/JointState with joints ``knob_x``, ``knob_y`` (positions only)."""
    return _joint_state(knobs.stamp_ns, frames.KNOB_JOINTS, (knobs.x, knobs.y), ())


def knobs_from_msg(msg: JointState) -> KnobAngles:
    """The knob angles in a JointState that names both knob joints."""
    (x, y), _ = _joints(msg, frames.KNOB_JOINTS, with_velocity=False)
    return KnobAngles(stamp_ns=stamp_from_msg(msg.header.stamp), x=x, y=y)


def tilt_command_to_msg(command: TiltCommand) -> Float64MultiArray:
    """std_msgs/Float64MultiArray ``[tilt_x, tilt_y]`` with a labelled one-dimensional layout."""
    msg = Float64MultiArray()
    msg.layout.dim = [MultiArrayDimension(label='board_tilt', size=2, stride=2)]
    msg.data = [command.x, command.y]
    return msg


def tilt_command_from_msg(msg: Float64MultiArray) -> TiltCommand:
    """The set-point in a two-element array; the layout is ignored, as forward controllers do."""
    if len(msg.data) != 2:
        raise EncodingError(f'tilt command must hold 2 values [tilt_x, tilt_y], got {len(msg.data)}')
    x, y = msg.data
    _finite((x, y), 'tilt command')
    return TiltCommand(x=x, y=y)


def envelope_to_msg(value: Envelope) -> String:
    """std_msgs/String carrying the envelope of ``value``."""
    return String(data=envelope.encode(value))


def envelope_from_msg(msg: String, cls: type[E]) -> E:
    """The value of type ``cls`` in a std_msgs/String envelope."""
    return envelope.decode(msg.data, cls)


_MARKER_TYPES = {
    ShapeKind.BOX: Marker.CUBE,
    ShapeKind.CYLINDER: Marker.CYLINDER,
    ShapeKind.SPHERE: Marker.SPHERE,
    ShapeKind.LINE_STRIP: Marker.LINE_STRIP,
    ShapeKind.ARROW: Marker.ARROW,
    ShapeKind.TEXT: Marker.TEXT_VIEW_FACING,
}


def shapes_to_marker_array(shapes: Sequence[Shape], *, frame_id: str, stamp_ns: int) -> MarkerArray:
    """visualization_msgs/MarkerArray drawing exactly ``shapes`` in ``frame_id``, replacing what was drawn before.

    The first marker is a DELETEALL, so every array is the whole picture: a viewer that joins late,
    or a subscriber that missed an array (the topics keep only the last), shows no stale marker.
    A shape's group is its namespace and its index within the group its id. Markers are
    ``frame_locked``: they move with the surface frame when a viewer's fixed frame is another one.
    """
    if not frame_id:
        raise EncodingError('markers need a frame_id (the surface frame they are drawn in)')
    header_stamp = stamp_to_msg(stamp_ns)
    clear = Marker(action=Marker.DELETEALL)
    clear.header.frame_id, clear.header.stamp = frame_id, header_stamp
    markers = [clear]
    ids: dict[str, int] = {}
    for shape in shapes:
        index = ids.get(shape.group, 0)
        ids[shape.group] = index + 1
        marker = Marker(ns=shape.group, id=index, type=_MARKER_TYPES[shape.kind], action=Marker.ADD,
                        frame_locked=True, text=shape.text)
        marker.header.frame_id, marker.header.stamp = frame_id, header_stamp
        (x, y, z), (sx, sy, sz), (r, g, b, a) = shape.position, shape.size, shape.rgba
        marker.pose.position = Point(x=float(x), y=float(y), z=float(z))
        marker.pose.orientation.z, marker.pose.orientation.w = math.sin(shape.yaw / 2), math.cos(shape.yaw / 2)
        marker.scale.x, marker.scale.y, marker.scale.z = float(sx), float(sy), float(sz)
        marker.color = ColorRGBA(r=float(r), g=float(g), b=float(b), a=float(a))
        marker.points = [Point(x=float(px), y=float(py), z=float(pz)) for px, py, pz in shape.points]
        markers.append(marker)
    return MarkerArray(markers=markers)
