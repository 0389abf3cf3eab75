"""``maze_driver``: owns the link to the maze's motor board and closes the tilt position loop.

Publishes the board tilt from the encoders on ``/maze/joint_states`` and the person's knobs on
``/maze/knobs`` at the board's rate (240 Hz); takes tilt set-points on
``/maze/tilt_controller/commands``. Every safety rule lives in
:class:`~lfo_primitives_ros.maze.driver.MazeDriverCore`; this node moves bytes and messages.

Modes (parameter ``mode``, settable at run time): ``hold`` keeps the board still, ``teleop`` lets
the knobs drive it (how a person plays and how demonstrations are recorded), ``agent`` follows the
commands. Nothing but hold is allowed before the board is levelled with the ``~/level`` service
(std_srvs/Trigger), or at start-up with ``level_on_start:=true``.

    ros2 run lfo_primitives_ros maze_driver --ros-args -p port:=/dev/ttyACM0
    ros2 service call /maze_driver/level std_srvs/srv/Trigger
    ros2 param set /maze_driver mode teleop

``port`` is the board's serial device, or ``udp://host:port`` for a board on the network (the
simulator offers both; :mod:`lfo_primitives_ros.devices.link`). The link is read on a thread of its
own (:class:`~lfo_primitives_ros.devices.supervisor.LinkSupervisor`) so each STATUS frame is answered
within a fraction of a millisecond; a lost link (an error, or no STATUS for ``link_timeout_s``) turns
the motors off, is reported on ``/diagnostics`` and is reopened without a restart.
"""

from __future__ import annotations

import sys
import threading
import time

from rcl_interfaces.msg import SetParametersResult
from rclpy.node import Node
from rclpy.parameter import Parameter
from std_msgs.msg import Float64MultiArray
from std_srvs.srv import Trigger

from lfo_msgs_py import codecs, topics
from lfo_msgs_py.ros.diagnostics import DiagnosticsPublisher, Health, Level
from lfo_msgs_py.ros.endpoints import publisher, subscription
from lfo_msgs_py.ros.params import Param, ParameterError, declare_parameters
from lfo_msgs_py.ros.runner import run_node
from lfo_msgs_py.values import BoardTilt, KnobAngles
from lfo_primitives_ros.devices.link import link_from_address
from lfo_primitives_ros.devices.supervisor import LinkParams, LinkSupervisor, Send
from lfo_primitives_ros.maze.board_protocol import BOARD_FORMAT, BoardStatus, Frame
from lfo_primitives_ros.maze.driver import DriverParams, DriverState, MazeDriverCore, Mode

_DRIVER = DriverParams()
_LINK = LinkParams()

PARAMS = (
    Param(name='port', type=str,
          description='The motor board: its serial device (e.g. /dev/ttyACM0), or udp://host:port on the network.'),
    Param(name='baud_rate', type=int, default=921600, low=9600, high=12_000_000, description='Serial line rate.'),
    Param(name='mode', type=str, default='hold', choices=tuple(m.value for m in Mode), read_only=False,
          description='hold, teleop (the knobs drive the board) or agent (commands drive it).'),
    Param(name='level_on_start', type=bool, default=False,
          description='Level the board as soon as the link is up (the board moves while levelling).'),
    Param(name='max_tilt', type=float, default=_DRIVER.max_tilt, low=0.001, high=0.2,
          description='Hard tilt limit (rad); commands beyond it are rejected.'),
    Param(name='max_rate', type=float, default=_DRIVER.max_rate, low=0.01, high=2.0, description='Tilt rate limit (rad/s).'),
    Param(name='knob_ratio', type=float, default=_DRIVER.knob_ratio, low=0.001, high=1.0,
          description='Board tilt per knob angle in teleop mode.'),
    Param(name='command_timeout_s', type=float, default=_DRIVER.command_timeout_s, low=0.01, high=5.0,
          description='In agent mode, hold the board when no valid command arrived for this long.'),
    Param(name='link_timeout_s', type=float, default=_LINK.timeout_s, low=0.01, high=10.0,
          description='Wall time without a STATUS frame after which the link is lost.'),
    Param(name='reconnect_period_s', type=float, default=_LINK.reconnect_period_s, low=0.05, high=60.0,
          description='How often to try reopening a lost link.'),
    Param(name='link_priority', type=int, default=_LINK.priority, low=0, high=99,
          description='Real-time (SCHED_FIFO) priority of the thread that answers the board, 0: the normal scheduler; '
                      'keeps the link up beside CPU-bound processes. Needs CAP_SYS_NICE or an rtprio limit, '
                      'else the thread stays normal (logged, and on /diagnostics).'),
    Param(name='resume_mode_after_link_loss', type=bool, default=False,
          description='Re-enter the mode (and level again if unlevelled) once the link is back (simulation); '
                      'otherwise hold until asked.'),
)


class MazeDriverNode(Node):
    def __init__(self) -> None:
        super().__init__('maze_driver')
        config = declare_parameters(self, PARAMS)
        try:
            self._core = MazeDriverCore(DriverParams(
                max_tilt=config['max_tilt'], max_rate=config['max_rate'], knob_ratio=config['knob_ratio'],
                command_timeout_s=config['command_timeout_s']))
        except ValueError as error:
            raise ParameterError(str(error)) from None
        try:
            link = link_from_address(config['port'], baud_rate=config['baud_rate'])
        except ValueError as error:
            raise ParameterError(f"parameter 'port': {error}") from None
        self._config = config
        self._lock = threading.Lock()
        self._level_requested = config['level_on_start']
        self._was_ready = False
        self._last_rejection = ''
        self._link = LinkSupervisor(
            link, BOARD_FORMAT, handle=self._on_frame, on_up=self._on_link_up, on_down=self._on_link_down,
            params=LinkParams(timeout_s=config['link_timeout_s'], reconnect_period_s=config['reconnect_period_s'],
                              priority=config['link_priority']))
        self._joint_pub = publisher(self, topics.MAZE_JOINT_STATES)
        self._knob_pub = publisher(self, topics.MAZE_KNOBS)
        subscription(self, topics.MAZE_TILT_COMMANDS, self._on_command)
        self.create_service(Trigger, '~/level', self._on_level)
        self.add_on_set_parameters_callback(self._on_parameters)
        self._diagnostics = DiagnosticsPublisher(self, hardware_id=config['port'],
                                                 tasks={'link': self._link_health, 'board': self._board_health})
        self._wanted_mode = Mode(config['mode'])
        # The mode asked for at start-up takes effect once the board is levelled.
        self._mode_pending = self._wanted_mode is not Mode.HOLD
        self._link.start(name='board_link')

    def destroy_node(self) -> None:
        self._link.stop()
        super().destroy_node()

    # -- ROS side ----------------------------------------------------------------------------------
    def _on_command(self, msg: Float64MultiArray) -> None:
        try:
            command = codecs.tilt_command_from_msg(msg)
            with self._lock:
                reason = self._core.command_tilt(command.x, command.y)
        except codecs.EncodingError as error:
            with self._lock:
                self._core.rejected_commands += 1
            reason = str(error)
        if reason and reason != self._last_rejection:
            self.get_logger().warn(f'rejected: {reason}')
        self._last_rejection = reason or ''

    def _on_parameters(self, parameters: list[Parameter]) -> SetParametersResult:
        for parameter in parameters:
            if parameter.name != 'mode':
                continue
            try:
                mode = Mode(parameter.value)
            except ValueError:
                return SetParametersResult(successful=False, reason=f'mode {parameter.value!r} is not one of hold, teleop, agent')
            with self._lock:
                reason = self._core.set_mode(mode)
            if reason:
                return SetParametersResult(successful=False, reason=reason)
            self._wanted_mode = mode
            self._mode_pending = False
            self.get_logger().info(f'mode {mode.value}')
        return SetParametersResult(successful=True)

    def _on_level(self, request: Trigger.Request, response: Trigger.Response) -> Trigger.Response:
        with self._lock:
            reason = self._core.start_levelling()
        if reason:
            response.success, response.message = False, reason
            return response
        deadline = time.monotonic() + self._core.params.level_timeout_s + 5.0
        while time.monotonic() < deadline:
            with self._lock:
                state, fault = self._core.state, self._core.fault
            if state is DriverState.READY:
                response.success, response.message = True, 'board levelled and encoders zeroed'
                self.get_logger().info(response.message)
                return response
            if state in (DriverState.UNLEVELLED, DriverState.LINK_LOST):
                break
            time.sleep(0.02)
        response.success = False
        response.message = f'levelling failed: {fault or state.value}'
        self.get_logger().error(response.message)
        return response

    def _apply_wanted_mode(self) -> None:
        with self._lock:
            reason = self._core.set_mode(self._wanted_mode)
        if reason:
            self.get_logger().warn(reason)
        else:
            self.get_logger().info(f'mode {self._wanted_mode.value}')

    # -- the link thread -----------------------------------------------------------------------------
    def _on_link_up(self) -> None:
        self.get_logger().info(f'motor board answering on {self._link.link.name} (link thread: {self._link.scheduling})')

    def _on_link_down(self, reason: str, was_up: bool) -> None:
        if not was_up:
            self.get_logger().warn(f'no motor board on {self._link.link.name}: {reason}; retrying')
            return
        with self._lock:
            self._core.link_lost()
        if self._config['resume_mode_after_link_loss']:
            self.get_logger().error(f'motor board link lost ({reason}): motors off; {self._wanted_mode.value} '
                                    'again once it is back')
            self._mode_pending = self._wanted_mode is not Mode.HOLD
            # Lost while levelling (or before): level again once it answers, if levelling was asked at start.
            self._level_requested = self._config['level_on_start']
        else:
            self.get_logger().error(f'motor board link lost ({reason}): motors off, mode hold; reconnecting')
            # The board resumes in hold; the parameter says so, and a new mode must be asked for.
            self._wanted_mode = Mode.HOLD
            self.set_parameters([Parameter('mode', value=Mode.HOLD.value)])

    def _on_frame(self, frame: Frame, send: Send) -> None:
        """Answer a STATUS frame (the board sends no other kind), then publish what it measured."""
        if not isinstance(frame, BoardStatus):
            return
        with self._lock:
            reply = self._core.on_status(frame)
            start_level = self._level_requested and self._core.state is DriverState.UNLEVELLED
            if start_level:
                self._level_requested = False
                self._core.start_levelling()
            tilt, rate, knobs = self._core.tilt, self._core.tilt_rate, self._core.knobs
            ready = self._core.levelled
        send(reply)
        if start_level:
            self.get_logger().info('levelling the board')
        stamp = self.get_clock().now().nanoseconds
        if ready:
            self._joint_pub.publish(codecs.board_tilt_to_msg(
                BoardTilt(stamp_ns=stamp, x=tilt[0], y=tilt[1], vx=rate[0], vy=rate[1])))
        self._knob_pub.publish(codecs.knobs_to_msg(KnobAngles(stamp_ns=stamp, x=knobs[0], y=knobs[1])))
        if ready and not self._was_ready:
            self.get_logger().info('board levelled: encoders zeroed at level')
        self._was_ready = ready
        if ready and self._mode_pending:
            self._mode_pending = False
            self._apply_wanted_mode()

    # -- health ----------------------------------------------------------------------------------------
    def _link_health(self) -> Health:
        values = self._link.figures()
        if not self._link.up:
            return Health(level=Level.ERROR, message='link to the motor board is down: motors off', values=values)
        return Health(level=Level.OK, message='motor board answering', values=values)

    def _board_health(self) -> Health:
        with self._lock:
            core = self._core
            values = {'state': core.state.value, 'mode': core.mode.value, 'rejected_commands': core.rejected_commands,
                      'watchdog_holds': core.watchdog_holds, 'tilt_x': f'{core.tilt[0]:.5f}', 'tilt_y': f'{core.tilt[1]:.5f}'}
            fault, state, holding = core.fault, core.state, core.holding_for_timeout
        if fault:
            return Health(level=Level.ERROR, message=fault, values=values)
        if state is not DriverState.READY:
            return Health(level=Level.WARN, message=f'board {state.value}: no motion until levelled', values=values)
        if holding:
            return Health(level=Level.WARN, message='no command for the timeout: holding', values=values)
        return Health(level=Level.OK, message=f'{core.mode.value} mode', values=values)


def main() -> None:
    sys.exit(run_node(MazeDriverNode, name='maze_driver'))
