"""``maze_sim``: the simulated marble maze cell, standing in for the board, its camera and motor board.

It publishes what the real cell would: 60 Hz camera images and camera info, and the motor board's
frames on an emulated device link at ``link_path`` that ``maze_driver`` opens like the real port: a
serial line (a pseudo terminal at that path), or with ``udp://127.0.0.1:PORT`` a board on the
network answering there. It owns simulated time (``/clock``), runs games as the paper plays them and,
with ``player:=demonstrator``, a scripted person turning the knobs (``/sim/demonstrator/intent``).
Ground truth goes to ``/sim/`` topics only: ``/sim/marble``, ``/sim/board`` and the games as the
simulator judges them, ``/sim/maze/game_events``. The cell's ``/maze/game_events`` come from the
``referee`` node, which judges from vision as on a real cell; to let it see a fall, the person's
hand holds a fallen (or stuck) marble off the board for ``hand_time_s`` before putting it back, and
the marble is off the board (not in the images) before the first game and between games. With
``await_nodes``, the first game's ``start_delay_s`` counts only once those nodes are up: an agent cell's
processes start in a few seconds on a quiet machine and in many more on a busy one, and a game started
before its controllers listen is lost to them (the agent cells name every node of their agent).

Time modes: ``real_time`` paces board periods against the wall clock (times ``real_time_factor``);
``synchronous`` simulates the next period as soon as the driver has answered the last STATUS
frame, and never before, so a run is deterministic for a seed and as fast as the driver allows,
however busy the machine. A driver that has not answered for ``sync_stall_s`` is sent the frame
again (it may have opened the port after the frame was sent) and reported as stalled on
``/diagnostics`` and in the log; simulated time stands still until it answers. The driver cannot
tell such a pause from a lost link, so give it a ``link_timeout_s`` longer than any pause of the
machine (the tests and the demonstration recorder use 10 s).

    ros2 run lfo_sim_bridge maze_sim --ros-args -p player:=demonstrator -p time_mode:=synchronous

Fault injection for tests: the service ``~/set_link_connected`` (std_srvs/SetBool) pulls the
board's cable out, or drops its network (false), and puts it back (true).
"""

from __future__ import annotations

import contextlib
import select
import sys
import threading
import time

import numpy as np
from rclpy.node import Node
from rosgraph_msgs.msg import Clock as ClockMsg
from sensor_msgs.msg import Image
from std_srvs.srv import SetBool

from lfo_msgs_py import codecs, frames, topics
from lfo_msgs_py.config import ConfigNotFound, resolve_config_path
from lfo_msgs_py.ros.diagnostics import DiagnosticsPublisher, Health, Level
from lfo_msgs_py.ros.endpoints import publisher
from lfo_msgs_py.ros.params import Param, ParameterError, declare_parameters
from lfo_msgs_py.ros.runner import run_node
from lfo_msgs_py.values import BoardTilt, GameEvent, GameEventKind, IntentLabel, ObjectState
from lfo_primitives_ros.maze.layout import LayoutError, load_layout
from lfo_primitives_ros.maze.referee import RefereeParams
from lfo_sim_bridge.camera import ENCODINGS, CameraModel, raw_image
from lfo_sim_bridge.device_link import peer_from_address
from lfo_sim_bridge.maze.cell import CellParams, SimulatedMazeCell
from lfo_sim_bridge.maze.demonstrator import Demonstrator, DemonstratorParams
from lfo_sim_bridge.maze.game import HandParams
from lfo_sim_bridge.maze.physics import MarbleParams
from lfo_sim_bridge.maze.render import MazeRenderer, RenderParams
from lfo_sim_bridge.maze.variant import FIELDS, NOMINAL, PREFIX, VariantError, variant_from_values
from lfo_sim_bridge.pacing import FramePacer
from lfo_vision.camera_info import CalibrationError, calibration_to_msg, load_calibration

_RULES = RefereeParams()

PARAMS = (
    Param(name='layout', type=str, default='maze/layouts/serpentine.yaml',
          description='Layout file; a relative path is looked up in the installed config directory.'),
    Param(name='seed', type=int, default=0, low=0, high=2**31 - 1, description='Seed of every random draw.'),
    Param(name='time_mode', type=str, default='real_time', choices=('real_time', 'synchronous'),
          description='Pace against the wall clock, or step as soon as the driver has answered.'),
    Param(name='real_time_factor', type=float, default=1.0, low=0.01, high=100.0,
          description='Simulated seconds per wall second in real_time mode.'),
    Param(name='sync_stall_s', type=float, default=0.5, low=0.01, high=60.0,
          description='In synchronous mode, wall seconds without the driver\'s answer after which the frame is '
                      'sent again and the driver reported as stalled; the simulation never steps without the answer.'),
    Param(name='link_path', type=str, default='/tmp/lfo_maze_board',
          description="Where the emulated motor board appears: its serial device's path (a symbolic link), "
                      'or udp://127.0.0.1:PORT to answer on that UDP port.'),
    Param(name='camera_calibration', type=str, default='maze/camera.yaml',
          description="Intrinsics of the simulated camera: the real camera's calibration file."),
    Param(name='camera_rate_hz', type=float, default=60.0, low=1.0, high=240.0,
          description='Camera frame rate; the board period (1/240 s) must divide the frame period.'),
    Param(name='publish_images', type=bool, default=True, description='Render and publish camera images.'),
    Param(name='image_encoding', type=str, default='bgr8', choices=ENCODINGS,
          description="The camera's images: colour pixels, or a Bayer sensor's raw image (the tracker demosaics it)."),
    Param(name='player', type=str, default='none', choices=('none', 'demonstrator'),
          description='Who turns the knobs: nobody, or the scripted demonstrator.'),
    Param(name='demonstration', type=str, default='',
          description="The layout's demonstration plan the demonstrator plays every game; empty: its plans in turn."),
    Param(name='games', type=int, default=0, low=0, high=100_000,
          description='Games to play before stopping play; 0 keeps starting new ones.'),
    Param(name='exit_after_games', type=bool, default=False,
          description='Exit (code 0) `game_pause_s` after the last of `games` games, ending a recording or an '
                      "experiment: the cell's referee, judging from vision, sees the game end only after it has."),
    Param(name='game_pause_s', type=float, default=2.0, low=0.0, high=60.0,
          description='Simulated pause between a goal and the next game.'),
    Param(name='start_delay_s', type=float, default=3.0, low=0.0, high=600.0,
          description='Simulated time before the first game starts (for levelling).'),
    Param(name='await_nodes', type=list[str], default=[],
          description="Nodes (by name) each up with its subscriptions before the first game's start delay counts: "
                      'controllers still loading when the game starts would cost the agent its first seconds.'),
    Param(name='stuck_timeout_s', type=float, default=_RULES.stuck_timeout_s, low=0.5, high=600.0,
          description='No progress along the reference path for this long is a stuck marble.'),
    Param(name='hand_time_s', type=float, default=2.0, low=0.0, high=60.0,
          description='How long the hand holds a fallen or stuck marble off the board before putting it back '
                      "past the failure; more than the referee's vanish_s, or it cannot see the marble gone."),
    Param(name='dynamics_noise', type=float, default=0.0, low=0.0, high=1.0,
          description='Standard deviation (m/s^2) of random accelerations added to the marble.'),
    Param(name='image_noise', type=float, default=2.0, low=0.0, high=50.0,
          description='Camera sensor noise (grey levels, standard deviation).'),
    Param(name='image_blur', type=bool, default=False, description='Blur images slightly (3x3 Gaussian).'),
    Param(name='lighting_gain', type=float, default=1.0, low=0.2, high=3.0,
          description='Brightness of the scene relative to nominal.'),
    Param(name='colour_gains', type=list[float], default=[1.0, 1.0, 1.0], length=3, low=0.0, high=3.0,
          description="The light's colour cast: b, g, r multipliers (1.25, 1, 0.8: bluish daylight)."),
    Param(name='knob_ratio', type=float, default=0.1, low=0.001, high=1.0,
          description="Board tilt per knob angle: the demonstrator's hands assume the driver's teleop ratio."),
    Param(name='progress_period_s', type=float, default=5.0, low=0.0, high=3600.0,
          description='Wall seconds between progress log lines; 0 logs none.'),
    Param(name='clock_rate_hz', type=float, default=240.0, low=1.0, high=240.0,
          description='How often /clock is published; must divide the board rate. Every node under '
                      'use_sim_time takes each one, which costs a Python node several per cent of a core at 240 Hz.'),
    # A board variant (config/maze/variants/*.yaml, lfo_sim_bridge/maze/variant.py): nominal unless a file sets it.
    Param(name=f'{PREFIX}name', type=str, default=NOMINAL.name, description='The board variant.'),
    Param(name=f'{PREFIX}description', type=str, default=NOMINAL.description,
          description='What the variant is and why its values are plausible.'),
    *(Param(name=field.key, type=list[float] if field.pair else float, description=field.description,
            default=list(field.nominal) if isinstance(field.nominal, tuple) else field.nominal,
            length=2 if field.pair else None, low=field.low, high=field.high) for field in FIELDS),
)

_CAMERA_FRAME = 'camera_optical_frame'


class Awaited:
    """The nodes the first game waits for, looked up in the ROS graph a few times a second of wall time.

    A node counts as up once it has a subscription: nodes create theirs at the end of construction,
    after loading a layout or a database. One not up after ``WARN_PERIOD_S`` is named in the log, then
    every ``WARN_PERIOD_S``, because a misspelt name would otherwise hold the cell in silence.
    """

    CHECK_PERIOD_S = 0.2
    WARN_PERIOD_S = 10.0

    def __init__(self, node: Node, names: list[str]) -> None:
        self._node = node
        self.names = list(names)
        self._since = time.monotonic()
        self._next_check = self._since
        self._next_warning = self._since + self.WARN_PERIOD_S
        if self.names:
            node.get_logger().info(f"the first game waits for {', '.join(self.names)}")

    def all_up(self) -> bool:
        """Whether every awaited node is up now; once true, nothing is awaited any more."""
        now = time.monotonic()
        if now < self._next_check:
            return False
        self._next_check = now + self.CHECK_PERIOD_S
        up = {name for name, namespace in self._node.get_node_names_and_namespaces()
              if name in self.names and self._subscribes(name, namespace)}
        missing = [name for name in self.names if name not in up]
        if missing:
            if now >= self._next_warning:
                self._next_warning = now + self.WARN_PERIOD_S
                self._node.get_logger().warn(
                    f"the first game still waits for {', '.join(missing)} after {now - self._since:.0f} s: "
                    "check that the cell starts them under these names")
            return False
        self._node.get_logger().info(f'{len(self.names)} awaited node(s) up after {now - self._since:.1f} s')
        self.names = []
        return True

    def _subscribes(self, name: str, namespace: str) -> bool:
        try:
            return bool(self._node.get_subscriber_names_and_types_by_node(name, namespace))
        except RuntimeError:  # rclpy's NodeNameNonExistentError: it left the graph since it was listed
            return False


def _periods(config: dict, name: str, board_rate_hz: float) -> int:
    """Board periods per event of a rate parameter, which must divide the board's rate."""
    periods = round(board_rate_hz / config[name])
    if abs(periods * config[name] - board_rate_hz) > 1e-6:
        raise ParameterError(f"parameter '{name}': {config[name]} Hz does not divide the board's {board_rate_hz:g} Hz")
    return periods


class MazeSimNode(Node):
    def __init__(self) -> None:
        super().__init__('maze_sim')
        config = declare_parameters(self, PARAMS)
        try:
            layout = load_layout(resolve_config_path(config['layout']))
        except (LayoutError, ConfigNotFound) as error:
            raise ParameterError(f"parameter 'layout': {error}") from None
        # rclpy ignores a file's parameters nobody declared: a misspelt variant key would leave the board nominal.
        unknown = sorted(name for name in getattr(self, '_parameter_overrides', {})
                         if name.startswith(PREFIX) and name not in config)
        if unknown:
            raise ParameterError(f"unknown variant parameter(s) {', '.join(unknown)}")
        try:
            variant = variant_from_values({name: tuple(value) if isinstance(value, list) else value
                                           for name, value in config.items() if name.startswith(PREFIX)},
                                          base=CellParams(
                                              marble=MarbleParams(acceleration_noise=config['dynamics_noise']),
                                              referee=RefereeParams(stuck_timeout_s=config['stuck_timeout_s']),
                                              hand=HandParams(time_s=config['hand_time_s'], short_of_goal=True)))
        except VariantError as error:
            raise ParameterError(str(error)) from None
        cell_params = variant.cell
        self._cell = SimulatedMazeCell(layout, cell_params, seed=config['seed'])
        self._frame_periods = _periods(config, 'camera_rate_hz', cell_params.board.status_rate_hz)
        self._clock_periods = _periods(config, 'clock_rate_hz', cell_params.board.status_rate_hz)
        self._config = config
        rng = np.random.default_rng(config['seed'] + 1)
        try:
            calibration = load_calibration(resolve_config_path(config['camera_calibration']))
        except (CalibrationError, ConfigNotFound) as error:
            raise ParameterError(f"parameter 'camera_calibration': {error}") from None
        self._camera = CameraModel.from_calibration(calibration)
        self._camera_info = calibration_to_msg(calibration, frame_id=_CAMERA_FRAME)
        self._renderer = MazeRenderer(layout, self._camera, RenderParams(
            noise_std=config['image_noise'], blur=config['image_blur'], lighting_gain=config['lighting_gain'],
            colour_gains=tuple(config['colour_gains'])), rng)
        self._player = None
        if config['player'] == 'demonstrator':
            try:
                self._player = Demonstrator(layout, DemonstratorParams(knob_ratio=config['knob_ratio']), rng,
                                            plan=config['demonstration'])
            except (KeyError, ValueError) as error:
                raise ParameterError(f"parameter 'demonstration': {error.args[0]}") from None
        try:
            self._link = peer_from_address(config['link_path'])
        except (ValueError, OSError) as error:
            raise ParameterError(f"parameter 'link_path': {error}") from None
        self._sync = config['time_mode'] == 'synchronous'

        self._clock_pub = publisher(self, topics.CLOCK)
        self._image_pub = publisher(self, topics.CAMERA_IMAGE)
        self._info_pub = publisher(self, topics.CAMERA_INFO)
        self._marble_pub = publisher(self, topics.sim_object_topic('marble'))
        self._board_pub = publisher(self, topics.SIM_BOARD)
        self._events_pub = publisher(self, topics.SIM_GAME_EVENTS)
        self._intent_pub = publisher(self, topics.SIM_INTENT)
        self.create_service(SetBool, '~/set_link_connected', self._set_link_connected)
        self._diagnostics = DiagnosticsPublisher(self, hardware_id='simulation', tasks={'simulation': self._health})

        self._lock = threading.Lock()
        self._stop = threading.Event()
        self.finished = False
        self._games_played = 0
        self._exit_s: float | None = None
        """When to exit after the last game (exit_after_games)."""
        self._awaited = Awaited(self, config['await_nodes'])
        self._next_game_s: float | None = None if self._awaited.names else config['start_delay_s']
        self._intents_sent = 0
        self._frames_published = 0
        self._driver_stalls = 0
        self._stalled_since: float | None = None
        self._driver_answered = False
        self._wall_start = time.monotonic()
        self._thread = threading.Thread(target=self._run, name='maze_sim', daemon=True)
        self.get_logger().info(
            f"layout '{layout.name}', motor board on {self._link.address}, {config['time_mode']} time, "
            f"player {config['player']}, board variant '{variant.name}'"
        )
        self._thread.start()

    def destroy_node(self) -> None:
        self._stop.set()
        if self._thread.is_alive():
            self._thread.join(timeout=2.0)
        self._link.close()
        super().destroy_node()

    # -- services -----------------------------------------------------------------------------------
    def _set_link_connected(self, request: SetBool.Request, response: SetBool.Response) -> SetBool.Response:
        with self._lock:
            if request.data:
                self._link.plug()
            else:
                self._link.unplug()
        response.success = True
        response.message = f"motor board link {'connected' if request.data else 'disconnected'} at {self._link.address}"
        self.get_logger().warn(response.message)
        return response

    # -- the simulation loop (its own thread, so pacing does not depend on the executor) -------------
    def _run(self) -> None:
        cell = self._cell
        pacer = FramePacer(frame_period_ns=round(cell.period_s * 1e9),
                           real_time_factor=self._config['real_time_factor'], start_wall_s=time.monotonic())
        progress_period = self._config['progress_period_s']
        next_progress = time.monotonic() + progress_period
        while not self._stop.is_set():
            if self._sync:
                self._await_answer(self._period())
            else:
                due = pacer.advance(time.monotonic())
                for _ in range(due):
                    self._period()
                if not due:
                    time.sleep(min(cell.period_s / self._config['real_time_factor'], 0.002))
            if progress_period and time.monotonic() >= next_progress:
                next_progress += progress_period
                self._log_progress()

    def _await_answer(self, status: bytes) -> None:
        """Block until the driver has answered ``status``, sending it again every ``sync_stall_s``.

        The first frames go out before the driver has the port open (opening it discards what
        was waiting), and a reconnecting driver has missed one: both are answered once sent again.
        Once the driver has answered anything, a wait that long is a stall, reported until it ends.
        """
        stall_s = self._config['sync_stall_s']
        started = time.monotonic()
        resend_at = started + stall_s
        while not self._stop.is_set():
            with self._lock:
                if self._cell.receive_answer(self._link.read()):
                    break
                fd = self._link.fileno()
            now = time.monotonic()
            if fd is None:  # the cable is out (fault injection): nobody can answer, so waiting is no stall
                started, resend_at = now, now + stall_s
                time.sleep(0.005)
                continue
            if now >= resend_at:
                if self._driver_answered and self._stalled_since is None:
                    self._stalled_since = started
                    self._driver_stalls += 1
                    self.get_logger().warn(
                        f'the driver has not answered STATUS frame {self._cell.board.last_sent_seq} for {now - started:.1f} s: '
                        f'simulated time stands still at {self._cell.time_s:.3f} s until it does')
                with self._lock:
                    self._link.write(status)
                resend_at = now + stall_s
            with contextlib.suppress(OSError):  # the cable pulled (another thread) since: the next round sees it
                select.select([fd], [], [], min(resend_at - now, 0.005))
        if self._stalled_since is not None:
            self.get_logger().info(f'the driver answered after {time.monotonic() - self._stalled_since:.1f} s; '
                                   'simulated time goes on')
            self._stalled_since = None
        self._driver_answered = True

    def _period(self) -> bytes:
        """Simulate one board period; the STATUS frame it sent."""
        cell = self._cell
        with self._lock:
            if not self._sync:  # in synchronous time the answer was taken in _await_answer, and nothing after it acts
                cell.receive(self._link.read())
            if self._player is not None:
                cell.board.knobs = list(self._player.knobs(cell.time_s, cell.physics.state, on_board=cell.marble_on_board))
            data, events = cell.step()
            self._link.write(data)
        now = cell.time_s
        if cell.periods % self._clock_periods == 0:
            self._clock_pub.publish(ClockMsg(clock=codecs.stamp_to_msg(round(now * 1e9))))
        for event in events:
            self._on_event(event)
        if self._awaited.names and self._awaited.all_up():
            self._next_game_s = now + self._config['start_delay_s']
        if self._next_game_s is not None and now >= self._next_game_s:
            self._next_game_s = None
            self._start_game()
        if self._exit_s is not None and now >= self._exit_s:
            self.get_logger().info(f'{self._games_played} game(s) played; exiting')
            self._exit_s = None
            self._stop.set()
            self.finished = True
        if cell.periods % self._frame_periods == 0:
            self._publish_frame(now)
        self._publish_intents()
        return data

    def _start_game(self) -> None:
        event = self._cell.start_game()
        if self._player is not None:
            self._player.restart(self._cell.time_s)
            plan = self._player.played
            self.get_logger().info(f"game {event.game}: the demonstrator plays plan '{plan.name}' {plan.route}".rstrip())
        self._on_event(event)

    def _on_event(self, event: GameEvent) -> None:
        self._events_pub.publish(codecs.envelope_to_msg(event))
        text = f'game {event.game}: {event.kind.value} at ({event.x:.3f}, {event.y:.3f}) m {event.detail}'.rstrip()
        if event.kind in (GameEventKind.FELL, GameEventKind.STUCK, GameEventKind.ABORTED):
            self.get_logger().warn(text)
        else:
            self.get_logger().info(text)
        if event.kind is GameEventKind.RESUMED and self._player is not None:
            self._player.resume_at(self._cell.time_s, event.x, event.y)
        if event.kind in (GameEventKind.GOAL, GameEventKind.ABORTED):
            self._games_played += 1
            games = self._config['games']
            if games == 0 or self._games_played < games:
                self._next_game_s = self._cell.time_s + self._config['game_pause_s']
            elif self._config['exit_after_games']:
                self._exit_s = self._cell.time_s + self._config['game_pause_s']

    def _publish_intents(self) -> None:
        if self._player is None:
            return
        for intent in self._player.intents[self._intents_sent:]:
            self._intent_pub.publish(codecs.envelope_to_msg(IntentLabel(
                stamp_ns=round(intent.time_s * 1e9), game=self._cell.referee.game, step=intent.index, kind=intent.kind)))
        self._intents_sent = len(self._player.intents)

    def _publish_frame(self, now: float) -> None:
        cell = self._cell
        stamp = codecs.stamp_to_msg(round(now * 1e9))
        tilt, rate = cell.board.tilt, cell.board.tilt_rate
        marble = cell.physics.state
        self._marble_pub.publish(codecs.object_state_to_msg(ObjectState(
            stamp_ns=round(now * 1e9), frame_id=frames.BOARD, object_name='marble',
            x=marble.x, y=marble.y, vx=marble.vx, vy=marble.vy)))
        self._board_pub.publish(codecs.board_tilt_to_msg(BoardTilt(
            stamp_ns=round(now * 1e9), x=tilt[0], y=tilt[1], vx=rate[0], vy=rate[1])))
        if not self._config['publish_images']:
            return
        seen = cell.seen_marble()  # a variant's calibration error: the vision finds the marble off its true place
        frame = self._renderer.render(tilt, (seen.x, seen.y) if cell.marble_on_board else None)
        encoding = self._config['image_encoding']
        raw = raw_image(frame, encoding)
        image = Image(height=raw.shape[0], width=raw.shape[1], encoding=encoding, step=raw.strides[0])
        image.header.stamp = stamp
        image.header.frame_id = _CAMERA_FRAME
        image.data.frombytes(raw.data)
        self._image_pub.publish(image)
        self._frames_published += 1
        self._camera_info.header.stamp = stamp
        self._info_pub.publish(self._camera_info)

    def _log_progress(self) -> None:
        cell = self._cell
        wall = time.monotonic() - self._wall_start
        referee = cell.referee
        self.get_logger().info(
            f'sim time {cell.time_s:.1f} s ({cell.time_s / wall:.2f}x real time), game {referee.game}, '
            f'progress {referee.progress:.3f}/{cell.layout.path.length:.3f} m, link '
            f"{'up' if self._link.connected else 'down'}"
        )

    def _health(self) -> Health:
        cell = self._cell
        values = {'sim_time_s': f'{cell.time_s:.3f}', 'game': cell.referee.game, 'link_errors': cell.link_errors,
                  'camera_frames': self._frames_published, 'driver_stalls': self._driver_stalls,
                  'stale_answers': cell.stale_answers, 'link_connected': self._link.connected}
        if not self._link.connected:
            return Health(level=Level.WARN, message='motor board link disconnected (fault injection)', values=values)
        stalled_since = self._stalled_since
        if stalled_since is not None:
            return Health(level=Level.WARN, values=values, message=(
                f'synchronous time stands still: the driver has not answered for {time.monotonic() - stalled_since:.1f} s'))
        return Health(level=Level.OK, message='simulating', values=values)


def main() -> None:
    sys.exit(run_node(MazeSimNode, name='maze_sim'))

