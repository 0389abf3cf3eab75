"""``arm_driver``: owns the link to the humanoid's joint controller and turns paddle commands into joint set-points.

Takes paddle commands on ``/hockey/paddle_trajectory`` (MultiDOFJointTrajectory, frame ``table``, joint
``paddle``: positions, velocities, time_from_start; z and rotation are the driver's: the paddle is held
flat on the table) and head set-points on ``/hockey/head_controller/commands`` ([pan, tilt]), or
follows a tracked object with the head (``gaze_object``); publishes the measured joints on
``/hockey/joint_states`` and the paddle's pose and velocity (forward kinematics) on
``/hockey/paddle_state`` at ``state_rate_hz`` of the controller's clock (100 Hz, the rate ros2_control's
controller manager runs joint_state_broadcaster at by default): the 500 Hz control loop is the driver's
business, and five times the messages would only load the graph and every bag that records the arm. Every safety rule lives in
:class:`~lfo_primitives_ros.hockey.arm_driver.ArmDriverCore`; this node moves bytes and messages.

The arm holds from start-up until ``~/enable`` (std_srvs/Trigger); ``~/stop`` brings it to a stop
within its limits and back to hold.

    ros2 run lfo_primitives_ros arm_driver --ros-args -p address:=udp://192.168.1.20:7600
    ros2 service call /arm_driver/enable std_srvs/srv/Trigger

The controller is read on a thread of its own (:class:`~lfo_primitives_ros.devices.supervisor.
LinkSupervisor`) so each STATE frame is answered within a fraction of a millisecond; a lost link is
an error on ``/diagnostics``, the arm held, and the link is reopened without a restart. When the process
falls behind (a busy machine), a STATE frame with a newer one already waiting is left unanswered
(counted as ``stale_frames_skipped``): the controller gets set-points for where it is, not for where
it was a backlog ago.
"""

from __future__ import annotations

import math
import select
import sys
import threading

import numpy as np
import pinocchio as pin
from nav_msgs.msg import Odometry
from rclpy.node import Node
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray
from std_srvs.srv import Trigger
from trajectory_msgs.msg import MultiDOFJointTrajectory

from lfo_msgs_py import codecs, frames, topics
from lfo_msgs_py.config import ConfigNotFound, resolve_config_path
from lfo_msgs_py.ros.diagnostics import DiagnosticsPublisher, Health, Level
from lfo_msgs_py.ros.endpoints import publisher, subscription
from lfo_msgs_py.ros.params import Param, ParameterError, declare_parameters
from lfo_msgs_py.ros.runner import run_node
from lfo_primitives_ros.devices.link import UdpLink, udp_endpoint
from lfo_primitives_ros.devices.supervisor import LinkParams, LinkSupervisor, Send
from lfo_primitives_ros.hockey.arm_driver import ArmDriverCore, ArmDriverParams, Mode, PaddleTrajectory
from lfo_primitives_ros.hockey.arm_protocol import ARM_FORMAT, JOINTS, ControllerState, Frame
from lfo_primitives_ros.hockey.humanoid import Humanoid, ModelError

_DRIVER = ArmDriverParams()
_LINK = LinkParams(timeout_s=0.05)

PARAMS = (
    Param(name='address', type=str, description='The joint controller: udp://host:port.'),
    Param(name='urdf', type=str, default='hockey/humanoid.urdf',
          description="The humanoid's URDF (joint_limits.yaml beside it); relative: in the installed config directory."),
    Param(name='table_length_m', type=float, default=_DRIVER.table_length_m, low=0.5, high=5.0, description='Surface length.'),
    Param(name='table_width_m', type=float, default=_DRIVER.table_width_m, low=0.3, high=3.0, description='Surface width.'),
    Param(name='paddle_radius_m', type=float, default=_DRIVER.paddle_radius_m, low=0.01, high=0.2,
          description='The paddle is kept this far (plus rim_clearance_m) from the rims and the centre line.'),
    Param(name='rim_clearance_m', type=float, default=_DRIVER.rim_clearance_m, low=0.0001, high=0.1,
          description="Kept between the paddle's edge and a rim, beyond its radius."),
    Param(name='command_timeout_s', type=float, default=_DRIVER.command_timeout_s, low=0.01, high=5.0,
          description='No valid command for this long: the paddle decelerates to a stop.'),
    Param(name='max_paddle_speed', type=float, default=_DRIVER.max_paddle_speed, low=0.05, high=5.0,
          description="The paddle reference's speed limit along each table axis (m/s)."),
    Param(name='max_paddle_acceleration', type=float, default=_DRIVER.max_paddle_acceleration, low=0.1, high=50.0,
          description="The paddle reference's acceleration limit along each table axis (m/s^2)."),
    Param(name='edge_braking', type=float, default=_DRIVER.edge_braking, low=0.1, high=50.0,
          description="The deceleration (m/s^2) the paddle's reference keeps in hand towards the reachable workspace's edges."),
    Param(name='head_pan_limits', type=list[float], default=list(_DRIVER.head_pan_limits), length=2, low=-1.2, high=1.2,
          description='[low, high] head pan (rad): at least four table markers stay in the camera view.'),
    Param(name='head_tilt_limits', type=list[float], default=list(_DRIVER.head_tilt_limits), length=2, low=-0.3, high=1.3,
          description='[low, high] head tilt (rad, positive looks down): at least four table markers in view.'),
    Param(name='gaze_object', type=str, default='',
          description="Follow this tracked object with the head (e.g. 'puck' -> /vision/puck); empty: head commands only."),
    Param(name='gaze_pan_gain', type=float, default=1.0, low=0.0, high=10.0,
          description='Head pan per radian of bearing to the gaze object.'),
    Param(name='gaze_timeout_s', type=float, default=0.2, low=0.01, high=5.0,
          description='No sighting of the gaze object for this long: the head goes back to gaze_home.'),
    Param(name='gaze_home', type=list[float], default=[0.0, 0.9], length=2,
          description=('Head [pan, tilt] (rad) while the gaze object is lost: where the camera sees the whole table, '
                       'so that the tracker finds its markers and the object again (held where it was lost, a head '
                       'that lost the markers would never see the object that is to bring it back).')),
    Param(name='link_timeout_s', type=float, default=_LINK.timeout_s, low=0.005, high=10.0,
          description='Wall time without a STATE frame after which the link is lost.'),
    Param(name='reconnect_period_s', type=float, default=_LINK.reconnect_period_s, low=0.05, high=60.0,
          description='How often to try reopening a lost link.'),
    Param(name='state_rate_hz', type=float, default=100.0, low=1.0, high=1000.0,
          description="Rate of /hockey/joint_states and /hockey/paddle_state, by the controller's clock "
                      '(at most its own 500 Hz).'),
)


class ArmDriverNode(Node):
    def __init__(self) -> None:
        super().__init__('arm_driver')
        config = declare_parameters(self, PARAMS)
        try:
            humanoid = Humanoid(resolve_config_path(config['urdf']))
        except (ConfigNotFound, ModelError) as error:
            raise ParameterError(f"parameter 'urdf': {error}") from None
        try:
            self._core = ArmDriverCore(humanoid, ArmDriverParams(
                table_length_m=config['table_length_m'], table_width_m=config['table_width_m'],
                paddle_radius_m=config['paddle_radius_m'], rim_clearance_m=config['rim_clearance_m'],
                command_timeout_s=config['command_timeout_s'], max_paddle_speed=config['max_paddle_speed'],
                max_paddle_acceleration=config['max_paddle_acceleration'], edge_braking=config['edge_braking'],
                head_pan_limits=tuple(config['head_pan_limits']), head_tilt_limits=tuple(config['head_tilt_limits'])))
        except ValueError as error:
            raise ParameterError(str(error)) from None
        try:
            link = UdpLink(*udp_endpoint(config['address']))
        except ValueError as error:
            raise ParameterError(f"parameter 'address': {error}") from None
        self._config = config
        self._lock = threading.Lock()
        self._state_period_s = 1.0 / config['state_rate_hz']
        self._state_due_s = 0.0
        """Controller time at which the joint and paddle states are next published."""
        self._skipped = 0
        """STATE frames left unanswered because a newer one was already waiting."""
        self._last_rejection = ''
        self._gaze_seen_s = -math.inf
        bounds = self._core.workspace.reachability.bounds()
        self.get_logger().info(f'reachable workspace with the paddle flat: x [{bounds[0]:.3f}, {bounds[1]:.3f}] m, '
                               f'y [{bounds[2]:.3f}, {bounds[3]:.3f}] m ({len(self._core.workspace.reachability.cells)} cells)')
        self._link = LinkSupervisor(link, ARM_FORMAT, handle=self._on_frame, on_up=self._on_link_up,
                                    on_down=self._on_link_down,
                                    params=LinkParams(timeout_s=config['link_timeout_s'],
                                                      reconnect_period_s=config['reconnect_period_s']))
        self._joint_pub = publisher(self, topics.HOCKEY_JOINT_STATES)
        self._paddle_pub = publisher(self, topics.HOCKEY_PADDLE_STATE)
        subscription(self, topics.HOCKEY_PADDLE_TRAJECTORY, self._on_trajectory)
        subscription(self, topics.HOCKEY_HEAD_COMMANDS, self._on_head)
        if config['gaze_object']:
            subscription(self, topics.vision_topic(config['gaze_object']), self._on_gaze)
        self.create_service(Trigger, '~/enable', self._on_enable)
        self.create_service(Trigger, '~/stop', self._on_stop)
        self._diagnostics = DiagnosticsPublisher(self, hardware_id=config['address'],
                                                 tasks={'link': self._link_health, 'arm': self._arm_health})
        self._link.start(name='arm_link')

    def destroy_node(self) -> None:
        self._link.stop()
        super().destroy_node()

    # -- ROS side ----------------------------------------------------------------------------------------
    def _rejected(self, reason: str | None) -> None:
        if reason and reason != self._last_rejection:
            self.get_logger().warn(f'rejected: {reason}')
        self._last_rejection = reason or ''

    def _on_trajectory(self, msg: MultiDOFJointTrajectory) -> None:
        with self._lock:
            try:
                reason = self._core.command(_trajectory(msg))
            except codecs.EncodingError as error:
                self._core.rejected_commands += 1
                reason = self._core.last_rejection = str(error)
        self._rejected(reason)

    def _on_head(self, msg: Float64MultiArray) -> None:
        if self._config['gaze_object']:
            return  # the head follows its object; commands would fight it
        with self._lock:
            if len(msg.data) != 2:
                self._core.rejected_commands += 1
                reason: str | None = f'head command has {len(msg.data)} values, not [pan, tilt]'
            else:
                reason = self._core.command_head(float(msg.data[0]), float(msg.data[1]))
        self._rejected(reason)

    def _on_gaze(self, msg: Odometry) -> None:
        """Point the head at the object: pan by its bearing from the head, tilt by its distance (both clamped)."""
        point = msg.pose.pose.position
        if not (math.isfinite(point.x) and math.isfinite(point.y)):
            return
        with self._lock:
            pan, tilt = self._core.gaze_angles(point.x, point.y, self._config['gaze_pan_gain'])
            self._core.command_head(pan, tilt)
            self._gaze_seen_s = self._core.time_s

    def _on_enable(self, request: Trigger.Request, response: Trigger.Response) -> Trigger.Response:
        with self._lock:
            reason = self._core.enable()
            homing = self._core.mode is Mode.HOMING
        response.success = reason is None
        response.message = reason or ('homing: to the rest posture in joint space, then following paddle commands'
                                      if homing else 'agent mode: following paddle commands')
        self.get_logger().info(response.message) if reason is None else self.get_logger().warn(response.message)
        return response

    def _on_stop(self, request: Trigger.Request, response: Trigger.Response) -> Trigger.Response:
        with self._lock:
            self._core.stop()
        response.success, response.message = True, 'stopping, then hold'
        self.get_logger().info(response.message)
        return response

    # -- the link thread ------------------------------------------------------------------------------------
    def _on_link_up(self) -> None:
        self.get_logger().info(f'joint controller answering on {self._link.link.name}; holding until enabled')

    def _on_link_down(self, reason: str, was_up: bool) -> None:
        with self._lock:
            self._core.link_lost()
        if was_up:
            self.get_logger().error(f'joint controller link lost ({reason}): arm held; reconnecting, hold until enabled')
        else:
            self.get_logger().warn(f'no joint controller on {self._link.link.name}: {reason}; retrying')

    def _on_frame(self, frame: Frame, send: Send) -> None:
        """Answer a STATE frame (the controller sends no other kind), then publish what it measured."""
        if not isinstance(frame, ControllerState):
            return
        if select.select([self._link.link.fileno()], [], [], 0)[0]:
            # A newer STATE is already waiting (this process fell behind): answer that one, not one the
            # controller has moved on from; the core's step spans both periods, within the same limits.
            self._skipped += 1
            return
        with self._lock:
            if self._config['gaze_object'] and self._core.time_s - self._gaze_seen_s > self._config['gaze_timeout_s']:
                self._core.command_head(*self._config['gaze_home'])
            reply = self._core.on_state(frame)
            # Due by the controller's clock: the rate holds whatever its period and however many stale frames were skipped.
            publish = self._core.time_s >= self._state_due_s - 1e-6
            if publish:
                self._state_due_s += self._state_period_s
                if self._state_due_s <= self._core.time_s:  # after a gap in the controller's time: from now on
                    self._state_due_s = self._core.time_s + self._state_period_s
            q, qd = self._core.q.copy(), self._core.qd.copy()
            paddle = self._core.paddle_state() if publish else None
        send(reply)
        if paddle is None:
            return
        stamp = self.get_clock().now().to_msg()
        joints = JointState(name=list(JOINTS), position=q.tolist(), velocity=qd.tolist())
        joints.header.stamp = stamp
        self._joint_pub.publish(joints)
        odometry = Odometry(child_frame_id='paddle')
        odometry.header.stamp, odometry.header.frame_id = stamp, frames.TABLE
        position, orientation = odometry.pose.pose.position, odometry.pose.pose.orientation
        position.x, position.y, position.z = paddle.position.tolist()
        orientation.x, orientation.y, orientation.z, orientation.w = _quaternion(paddle.rotation)
        twist = odometry.twist.twist
        twist.linear.x, twist.linear.y, twist.linear.z = paddle.linear_velocity.tolist()
        twist.angular.x, twist.angular.y, twist.angular.z = paddle.angular_velocity.tolist()
        self._paddle_pub.publish(odometry)

    # -- health --------------------------------------------------------------------------------------------
    def _link_health(self) -> Health:
        link = self._link
        values = {**link.figures(), 'stale_frames_skipped': self._skipped}
        if not link.up:
            return Health(level=Level.ERROR, message='link to the joint controller is down: arm held', values=values)
        return Health(level=Level.OK, message='joint controller answering', values=values)

    def _arm_health(self) -> Health:
        with self._lock:
            core = self._core
            values = {'mode': core.mode.value, 'rejected_commands': core.rejected_commands,
                      'clamped_targets': core.clamped_targets, 'ik_failures': core.ik_failures,
                      'timeouts': core.timeouts, 'shaping_limited': core.shaping_limited, 'resyncs': core.resyncs,
                      'controller_flags': int(core.flags), 'last_rejection': core.last_rejection}
            mode, timed_out, fault = core.mode, core.stopped_for_timeout, bool(int(core.flags) & 8)
        if fault:
            return Health(level=Level.ERROR, message='the joint controller reports a fault: arm held', values=values)
        if mode is Mode.HOLD:
            return Health(level=Level.WARN, message='hold: call ~/enable to follow commands', values=values)
        if timed_out:
            return Health(level=Level.WARN, message='no command for the timeout: stopped', values=values)
        return Health(level=Level.OK, message=f'{mode.value} mode', values=values)


def _trajectory(msg: MultiDOFJointTrajectory) -> PaddleTrajectory:
    """The command in a message (the one definition of it: :func:`lfo_msgs_py.codecs.paddle_trajectory_from_msg`);
    raises EncodingError for a message that is no paddle command in the table frame (the core judges the values)."""
    decoded = codecs.paddle_trajectory_from_msg(msg)
    if decoded.frame_id != frames.TABLE:
        raise codecs.EncodingError(f"frame {decoded.frame_id!r}: paddle commands are in the '{frames.TABLE}' frame")
    return PaddleTrajectory.from_points(decoded.points)


def _quaternion(rotation: np.ndarray) -> tuple[float, float, float, float]:
    """x, y, z, w of a rotation matrix."""
    quaternion = pin.Quaternion(rotation)
    return float(quaternion.x), float(quaternion.y), float(quaternion.z), float(quaternion.w)


def main() -> None:
    sys.exit(run_node(ArmDriverNode, name='arm_driver'))
