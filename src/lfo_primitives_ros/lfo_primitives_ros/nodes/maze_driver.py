"""``maze_driver``: owns the serial link to the maze's motor board and closes the tilt position loop.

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

The link is read on a thread of its own so each STATUS frame is answered within a fraction of a
millisecond; a lost link is reported on ``/diagnostics`` and reopened without a restart.
"""

from __future__ import annotations

import sys
import threading
import time

import serial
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
from lfo_primitives_ros.maze.board_protocol import BoardStatus, FrameDecoder
from lfo_primitives_ros.maze.driver import DriverParams, DriverState, MazeDriverCore, Mode

PARAMS = (
    Param(name='port', type=str, description='Serial device of the motor board (e.g. /dev/ttyACM0).'),
    Param(name='baud_rate', type=int, default=921600, low=9600, high=12_000_000, description='Serial line rate.'),
    Param(name='mode', type=str, default='hold', choices=tuple(m.value for m in Mode), read_only=False,
          description='hold, teleop (the knobs drive the board) or agent (commands drive it).'),
    Param(name='level_on_start', type=bool, default=False,
          description='Level the board as soon as the link is up (the board moves while levelling).'),
    Param(name='max_tilt', type=float, default=0.06, low=0.001, high=0.2,
          description='Hard tilt limit (rad); commands beyond it are rejected.'),
    Param(name='max_rate', type=float, default=0.5, low=0.01, high=2.0, description='Tilt rate limit (rad/s).'),
    Param(name='knob_ratio', type=float, default=0.1, low=0.001, high=1.0,
          description='Board tilt per knob angle in teleop mode.'),
    Param(name='command_timeout_s', type=float, default=0.1, low=0.01, high=5.0,
          description='In agent mode, hold the board when no valid command arrived for this long.'),
    Param(name='link_timeout_s', type=float, default=0.1, low=0.01, high=10.0,
          description='Wall time without a STATUS frame after which the link is lost.'),
    Param(name='reconnect_period_s', type=float, default=0.5, low=0.05, high=60.0,
          description='How often to try reopening a lost link.'),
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
        self._config = config
        self._lock = threading.Lock()
        self._stop = threading.Event()
        self._link_up = False
        self._level_requested = config['level_on_start']
        self._statuses = 0
        self._was_ready = False
        self._decoder = FrameDecoder()
        self._last_rejection = ''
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
        self._thread = threading.Thread(target=self._run_link, name='board_link', daemon=True)
        self._thread.start()

    def destroy_node(self) -> None:
        self._stop.set()
        self._thread.join(timeout=2.0)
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
    def _run_link(self) -> None:
        port = self._config['port']
        lost_logged = False
        while not self._stop.is_set():
            try:
                link = serial.Serial(port, self._config['baud_rate'], timeout=0.01)
            except (serial.SerialException, OSError) as error:
                if not lost_logged:
                    self.get_logger().warn(f'cannot open motor board at {port}: {error}; retrying')
                    lost_logged = True
                self._stop.wait(self._config['reconnect_period_s'])
                continue
            self.get_logger().info(f'motor board link open at {port}')
            lost_logged = False
            try:
                self._serve(link)
            except (serial.SerialException, OSError) as error:
                self.get_logger().error(f'motor board link failed: {error}')
            finally:
                link.close()
                with self._lock:
                    self._core.link_lost()
            if self._stop.is_set():
                break  # shutting down: the link was closed on purpose
            if self._link_up and self._config['resume_mode_after_link_loss']:
                self.get_logger().error(f'motor board link lost: motors off; {self._wanted_mode.value} '
                                        'again once it is back')
                self._mode_pending = self._wanted_mode is not Mode.HOLD
                # Lost while levelling (or before): level again once it answers, if levelling was asked at start.
                self._level_requested = self._config['level_on_start']
            elif self._link_up:
                self.get_logger().error('motor board link lost: motors off, mode hold; reconnecting')
                # The board resumes in hold; the parameter says so, and a new mode must be asked for.
                self._wanted_mode = Mode.HOLD
                self.set_parameters([Parameter('mode', value=Mode.HOLD.value)])
            self._link_up = False
            self._stop.wait(self._config['reconnect_period_s'])

    def _serve(self, link: serial.Serial) -> None:
        timeout = self._config['link_timeout_s']
        last_status = time.monotonic()
        while not self._stop.is_set():
            data = link.read(max(1, link.in_waiting))
            now = time.monotonic()
            for frame in self._decoder.feed(data):
                if isinstance(frame, BoardStatus):
                    last_status = now
                    self._on_status(link, frame)
            if now - last_status > timeout:
                if self._link_up:
                    raise serial.SerialException(f'no status frame for {timeout:g} s')
                last_status = now  # never up yet: keep waiting quietly

    def _on_status(self, link: serial.Serial, status: BoardStatus) -> None:
        with self._lock:
            reply = self._core.on_status(status)
            start_level = self._level_requested and self._core.state is DriverState.UNLEVELLED
            if start_level:
                self._level_requested = False
                self._core.start_levelling()
            tilt, rate, knobs = self._core.tilt, self._core.tilt_rate, self._core.knobs
            ready = self._core.levelled
        link.write(reply)
        if not self._link_up:
            self._link_up = True
            self.get_logger().info('motor board answering')
        if start_level:
            self.get_logger().info('levelling the board')
        self._statuses += 1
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
        values = {'port': self._config['port'], 'status_frames': self._statuses, 'dropped_frames': self._decoder.dropped}
        if not self._link_up:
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
