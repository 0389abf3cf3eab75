"""``hockey_sim``: the simulated air hockey cell, standing in for the table, the servo computer, the head camera and the person.

It publishes what the real cell would: the head camera's images and camera info at 60 Hz (sensor-data
QoS), and the joint controller's STATE frames on an emulated UDP peer at ``controller_address`` that
``arm_driver`` reaches as it reaches the real servo computer. The scripted person plays the far end
(``/sim/demonstrator/intent`` carries their intended primitives). Ground truth goes to ``/sim/`` topics
only: ``/sim/puck`` (while in play), ``/sim/robot_paddle``, ``/sim/person_paddle`` and
``/sim/hockey/joint_states`` with each camera frame, stamped as its image, and the rules' judgement of
play (serves, goals with the score, re-serves: they decide where the puck is put) on
``/sim/hockey/game_events``, logged. The cell's games are judged from the camera by the ``referee``
node (``task:=hockey``) on ``/hockey/game_events``, as on a real table, which has no goal sensors here.
It owns simulated time (``/clock``, with each camera frame, before it).

Once the driver answers, the simulator's operator enables the arm (``arm_enable_service``, the driver's
``~/enable``), so the robot plays; an empty name leaves the arm holding.

Time modes: ``real_time`` paces controller periods against the wall clock (times ``real_time_factor``).
``synchronous`` moves on only once the graph has answered: each STATE frame by the driver's SETPOINTS,
each camera frame by the tracker's estimates stamped with it (``sync_on_tracker``) and, when they hold
the puck, by the next paddle plan (``sync_on_plans``: what a player made of the frame; given up after
``sync_plan_wait_s``, as the agent plans only while a primitive runs), which must have come
``sync_latency_s`` after the frame (the periods in between are simulated while the tracker works: a
fixed vision-to-command latency, as a real cell has one). So a run is the seed's, and as fast as the
graph allows, however busy the machine. Before the first period the scene at rest is sent every
``sync_stall_s`` until the tracker answers (it is starting), and the first STATE frame until the driver
does; in synchronous time the arm is enabled before the second period. After that a STATE frame
unanswered for ``sync_stall_s`` is sent again and reported as a stall (simulated time stands still), and
a camera frame the tracker does not answer (it saw nothing in it) is given up after that wait and
counted. Give the driver a ``link_timeout_s`` longer than any pause of the machine (the tests and
``scripts/hockey_play.py`` use 10 s).

    ros2 run lfo_sim_bridge hockey_sim --ros-args --params-file config/hockey/cell.yaml \\
        --params-file config/hockey/sim.yaml -p time_mode:=synchronous

The drill scene (``drills:=true``, simulation only): nobody serves, the person rests with their mallet in a
corner at their end (out of the way of shots at their goal), and the puck waits beside the table until put down
at rest where ``/sim/hockey/put_puck`` (geometry_msgs/PointStamped, ``table`` frame, m) says, wherever it was;
a SERVED event on ``/sim/hockey/game_events`` at that place says it is down. After a goal (or off the table,
or 15 s on one half) it waits off the table again. A place that cannot be (not finite, another frame, off the
table or into a rim, under a paddle; or any put outside the drill scene) is refused: a warning saying why,
counted on ``/diagnostics``, and nothing moves. ``scripts/hockey_live_drills.py`` takes the harness's shot
drills through the live graph with it.

``duration_s`` ends the run (exit code 0) after that much simulated time, the end of a game played to time:
an ``ended`` event on ``/sim/hockey/game_events`` gives the final score.
"""

from __future__ import annotations

import contextlib
import math
import select
import sys
import threading
import time
from collections import Counter
from pathlib import Path

from geometry_msgs.msg import PointStamped
from nav_msgs.msg import Odometry
from rclpy.node import Node
from rclpy.task import Future
from rosgraph_msgs.msg import Clock as ClockMsg
from sensor_msgs.msg import Image, JointState
from std_srvs.srv import Trigger
from trajectory_msgs.msg import MultiDOFJointTrajectory

from lfo_msgs_py import codecs, frames, topics
from lfo_msgs_py.config import ConfigNotFound, resolve_config_path
from lfo_msgs_py.ros.diagnostics import DiagnosticsPublisher, Health, Level
from lfo_msgs_py.ros.endpoints import publisher, subscription
from lfo_msgs_py.ros.params import Param, ParameterError, declare_parameters
from lfo_msgs_py.ros.runner import run_node
from lfo_msgs_py.values import GameEvent, GameEventKind, ObjectState
from lfo_primitives_ros.devices.link import udp_endpoint
from lfo_primitives_ros.hockey.humanoid import Humanoid, ModelError
from lfo_primitives_ros.hockey.table import TableError, load_table
from lfo_sim_bridge.camera import Pinhole
from lfo_sim_bridge.device_link import UdpPeer
from lfo_sim_bridge.hockey.cell import CellParams, SimulatedHockeyCell, Snapshot, hand_aside
from lfo_sim_bridge.hockey.person import PersonParams
from lfo_sim_bridge.hockey.render import HeadCameraParams
from lfo_sim_bridge.hockey.rules import PERSON, ROBOT, RulesParams
from lfo_sim_bridge.hockey.vision_check import Cell
from lfo_sim_bridge.lockstep import AnswerWait
from lfo_sim_bridge.pacing import FramePacer
from lfo_vision.camera_info import CalibrationError, calibration_to_msg, load_calibration
from lfo_vision.config import load_tracker_params

_RULES = RulesParams()
_OBJECTS = ('puck', 'robot_paddle', 'person_paddle')
_CAMERA_FRAME = 'head_camera_optical'

PARAMS = (
    Param(name='table', type=str, default='hockey/table.yaml',
          description='The table file; a relative path is looked up in the installed config directory.'),
    Param(name='urdf', type=str, default='hockey/humanoid.urdf', description="The humanoid's URDF (the driver's too)."),
    Param(name='vision', type=str, default='hockey/vision.yaml',
          description="blob_tracker's parameter file: the table markers are drawn where it says they are."),
    Param(name='camera_calibration', type=str, default='hockey/camera.yaml',
          description='Intrinsics of the head camera: the real camera\'s calibration file.'),
    Param(name='seed', type=int, default=0, low=0, high=2**31 - 1, description='Seed of every random draw.'),
    Param(name='time_mode', type=str, default='real_time', choices=('real_time', 'synchronous'),
          description='Pace against the wall clock, or step as soon as the graph has answered.'),
    Param(name='real_time_factor', type=float, default=1.0, low=0.01, high=100.0,
          description='Simulated seconds per wall second in real_time mode.'),
    Param(name='sync_stall_s', type=float, default=0.5, low=0.01, high=60.0,
          description='In synchronous mode, wall seconds without an answer after which it is asked for again '
                      '(a camera frame is given up) and the wait reported as a stall.'),
    Param(name='sync_on_tracker', type=bool, default=True,
          description="In synchronous mode, wait for the tracker's answer to each camera frame: its estimates, or its "
                      'annotated image (blob_tracker publish_debug_image: true) when it saw nothing.'),
    Param(name='sync_on_plans', type=bool, default=True,
          description='In synchronous mode, after a frame whose estimates hold the puck, wait for the next paddle plan.'),
    Param(name='sync_plan_wait_s', type=float, default=5.0, low=0.001, high=60.0,
          description='In synchronous mode, wall seconds a frame the tracker answered waits for its plan before it is given '
                      "up (a player that plans only while a primitive runs, the agent's, makes none between them)."),
    Param(name='sync_latency_s', type=float, default=0.008, low=0.0, high=0.1,
          description='In synchronous mode, simulated time after a camera frame by which its answer must have come: '
                      "the vision-to-command latency the robot plays with (the driver's set-points meanwhile overlap "
                      'with the tracker\'s work).'),
    Param(name='controller_address', type=str, default='udp://127.0.0.1:7600',
          description="Where the emulated joint controller answers (arm_driver's address); loopback only."),
    Param(name='arm_enable_service', type=str, default='/arm_driver/enable',
          description="Called once the driver answers, so the robot plays (std_srvs/Trigger); empty: the arm holds."),
    Param(name='arm_enable_answer_s', type=float, default=2.0, low=0.05, high=60.0,
          description="Wall seconds an answer from arm_enable_service is awaited before it is asked again: a response "
                      "is lost when the driver sends it before discovering this node's response reader."),
    Param(name='publish_images', type=bool, default=True, description='Render and publish camera images.'),
    Param(name='camera_rate_hz', type=float, default=60.0, low=1.0, high=500.0, description='Camera frame rate.'),
    Param(name='image_noise', type=float, default=HeadCameraParams().noise_std, low=0.0, high=50.0,
          description='Camera sensor noise (grey levels, standard deviation).'),
    Param(name='person', type=bool, default=True, description='The scripted person plays the far end (false: idle hand).'),
    Param(name='drills', type=bool, default=False,
          description='The drill scene: nobody serves, the person rests in a corner at their end, the puck is put down '
                      'where /sim/hockey/put_puck says.'),
    Param(name='first_server', type=str, default=_RULES.first_server, choices=(ROBOT, PERSON),
          description='Who serves first.'),
    Param(name='serve_delay_s', type=float, default=_RULES.serve_delay_s, low=0.0, high=60.0,
          description='Simulated time the puck is out of play after a goal before the serve.'),
    Param(name='side_limit_s', type=float, default=_RULES.side_limit_s, low=0.5, high=600.0,
          description='A puck on one half for longer than this is re-served by the other side.'),
    Param(name='duration_s', type=float, default=0.0, low=0.0, high=1e6,
          description='Simulated seconds to play before exiting (code 0); 0 plays on.'),
    Param(name='progress_period_s', type=float, default=5.0, low=0.0, high=3600.0,
          description='Wall seconds between progress log lines; 0 logs none.'),
)


class HockeySimNode(Node):
    def __init__(self) -> None:
        super().__init__('hockey_sim')
        config = declare_parameters(self, PARAMS)
        self._config = config
        try:
            table = load_table(_config_file(config, 'table'))
            urdf = _config_file(config, 'urdf')
            humanoid = Humanoid(urdf)
            tracker = load_tracker_params(_config_file(config, 'vision'))
            calibration = load_calibration(_config_file(config, 'camera_calibration'))
        except (TableError, ModelError, CalibrationError, OSError, ValueError) as error:
            raise ParameterError(str(error)) from None
        try:
            peer = UdpPeer(*udp_endpoint(config['controller_address']))
        except (ValueError, OSError) as error:
            raise ParameterError(f"parameter 'controller_address': {error}") from None
        # The markers drawn where and as large as the tracker expects them (the vision file says).
        camera = Cell(table=table, humanoid=humanoid, camera=Pinhole.from_calibration(calibration), tracker=tracker,
                      urdf=urdf).head_camera(HeadCameraParams(noise_std=config['image_noise']), seed=config['seed'] + 2)
        drills = config['drills']
        try:
            params = CellParams(rules=RulesParams(first_server=config['first_server'], serve_delay_s=config['serve_delay_s'],
                                                  side_limit_s=config['side_limit_s'], serves=not drills),
                                person=PersonParams(), camera_rate_hz=config['camera_rate_hz'],
                                person_plays=config['person'] and not drills, person_hand=hand_aside(table) if drills else None)
            self._cell = SimulatedHockeyCell(table, urdf, peer, camera=camera, params=params, seed=config['seed'])
        except ValueError as error:
            raise ParameterError(str(error)) from None
        self._camera_info = calibration_to_msg(calibration, frame_id=_CAMERA_FRAME)
        self._sync = config['time_mode'] == 'synchronous'
        self._tracker_sync = self._sync and config['sync_on_tracker'] and config['publish_images']
        self._hold_reported = False
        self._pending_frame: Snapshot | None = None
        """In synchronous time, the frame whose answer is awaited once ``sync_latency_s`` has passed."""

        self._clock_pub = publisher(self, topics.CLOCK)
        self._image_pub = publisher(self, topics.CAMERA_IMAGE)
        self._info_pub = publisher(self, topics.CAMERA_INFO)
        self._truth_pubs = {name: publisher(self, topics.sim_object_topic(name)) for name in _OBJECTS}
        self._joints_pub = publisher(self, topics.SIM_HOCKEY_JOINTS)
        self._sim_events_pub = publisher(self, topics.SIM_HOCKEY_GAME_EVENTS)
        self._intent_pub = publisher(self, topics.SIM_INTENT)

        # What the graph made of the frames: the newest stamp of each estimate and of the paddle plans.
        self._answers = threading.Condition()
        self._tracked_ns = dict.fromkeys((*_OBJECTS, 'image'), -1)
        self._plans = 0
        self._plan_ns = -1
        """The newest plan's stamp: a player stamps it with the time it planned at, the frame's (/clock came with it)."""
        for name in _OBJECTS:
            subscription(self, topics.vision_topic(name), lambda msg, n=name: self._on_estimate(n, msg))
        subscription(self, topics.HOCKEY_PADDLE_TRAJECTORY, self._on_plan)
        if self._tracker_sync:  # the annotated image comes for every frame processed, whatever was seen in it
            subscription(self, topics.VISION_DEBUG_IMAGE, lambda msg: self._on_estimate('image', msg))

        self._enable = self.create_client(Trigger, config['arm_enable_service']) if config['arm_enable_service'] else None
        self._enable_call: Future | None = None
        self._enable_next_s = 0.0
        """When ``_enable_call`` is next made (once refused: a second later), or given up (while it is awaited)."""
        self.arm_enabled = False

        self._driver_wait = AnswerWait(config['sync_stall_s'])
        self._frame_wait = AnswerWait(config['sync_stall_s'])
        self._frames_published = 0
        self._plans_missed = 0
        """Frames the tracker answered with the puck that no plan followed within ``sync_plan_wait_s``."""
        self._waited: Counter[str] = Counter()
        """Wall seconds spent waiting for each side's answers in synchronous time (where the time goes)."""
        self._intents_sent = 0
        self._score = {ROBOT: 0, PERSON: 0}
        self._puts_lock = threading.Lock()
        self._puts: list[tuple[float, float]] = []
        """Places asked for on /sim/hockey/put_puck, applied by the simulation thread at its next period."""
        self._put_counts: Counter[str] = Counter()
        self._last_refusal = ''
        subscription(self, topics.SIM_HOCKEY_PUT_PUCK, self._on_put)
        self._stop = threading.Event()
        self.finished = False
        self._wall_start = time.monotonic()
        self._diagnostics = DiagnosticsPublisher(self, hardware_id='simulation', tasks={'simulation': self._health})
        self._thread = threading.Thread(target=self._run, name='hockey_sim', daemon=True)
        self.get_logger().info(f"table '{table.name}', joint controller on {peer.address}, {config['time_mode']} time, "
                               f"person {'playing' if config['person'] and not drills else 'idle'}"
                               + ('; drill scene: the puck is put down on /sim/hockey/put_puck' if drills else ''))
        self._thread.start()

    def destroy_node(self) -> None:
        self._stop.set()
        with self._answers:
            self._answers.notify_all()
        if self._thread.is_alive():
            self._thread.join(timeout=2.0)
        self._cell.peer.close()
        super().destroy_node()

    # -- the graph's answers (executor thread) ---------------------------------------------------------
    def _on_estimate(self, name: str, msg: Odometry | Image) -> None:
        stamp = codecs.stamp_from_msg(msg.header.stamp)
        with self._answers:
            self._tracked_ns[name] = max(self._tracked_ns[name], stamp)
            self._answers.notify_all()

    def _on_plan(self, msg: MultiDOFJointTrajectory) -> None:
        stamp = codecs.stamp_from_msg(msg.header.stamp)
        with self._answers:
            self._plans += 1
            self._plan_ns = max(self._plan_ns, stamp)
            self._answers.notify_all()

    def _on_put(self, msg: PointStamped) -> None:
        if msg.header.frame_id != frames.TABLE:
            self._refuse(f"frame {msg.header.frame_id!r} is not the table's ({frames.TABLE!r})")
            return
        with self._puts_lock:
            self._puts.append((msg.point.x, msg.point.y))

    def _refuse(self, why: str) -> None:
        self._put_counts['refused'] += 1
        self._last_refusal = why
        self.get_logger().warn(f'puck not put down: {why}')

    # -- the simulation loop (its own thread, so pacing does not depend on the executor) -----------------
    def _run(self) -> None:
        cell = self._cell
        pacer = FramePacer(frame_period_ns=round(cell.period_s * 1e9), real_time_factor=self._config['real_time_factor'],
                           start_wall_s=time.monotonic())
        progress_period = self._config['progress_period_s']
        next_progress = time.monotonic() + progress_period
        duration = self._config['duration_s']
        if self._sync and self._tracker_sync:
            self._publish_frame(cell.snapshot())  # the scene before play: nothing moves until the tracker sees it
            self._await_frame(cell.snapshot(), until_answered=True)
        while not self._stop.is_set():
            if self._sync:
                self._period()
                self._await_driver()
                if not self.arm_enabled:
                    self._await_enabled()
                elif not cell.peer.enabled and not self._hold_reported:
                    self._hold_reported = True
                    self.get_logger().warn('the arm driver is holding (stopped, or its link was lost): nobody enables it again')
            else:
                due = pacer.advance(time.monotonic())
                for _ in range(due):
                    self._period()
                self._keep_enabled()
                if not due:
                    time.sleep(min(cell.period_s / self._config['real_time_factor'], 0.002))
            if progress_period and time.monotonic() >= next_progress:
                next_progress += progress_period
                self._log_progress()
            if duration and cell.time_s >= duration - 1e-9:
                self._on_event(cell.rules.end(cell.time_s))  # the final whistle, with the score
                self._log_progress()
                self.get_logger().info(f'{duration:g} s of play simulated; exiting')
                self._stop.set()
                self.finished = True

    def _period(self) -> None:
        with self._puts_lock:
            puts, self._puts = self._puts, []
        for x, y in puts:
            try:
                put = self._cell.put_puck(x, y)
            except ValueError as error:
                self._refuse(str(error))
                continue
            self._put_counts['put'] += 1
            for event in put:
                self._on_event(event)
        events, snapshot = self._cell.step()
        for event in events:
            self._on_event(event)
        self._publish_intents()
        pending = self._pending_frame
        if pending is not None and self._cell.time_s >= pending.time_s + self._config['sync_latency_s'] - 1e-9:
            self._pending_frame = None
            self._await_frame(pending)
        if snapshot is not None:
            self._publish_frame(snapshot)
            if self._sync and self._tracker_sync:
                self._pending_frame = snapshot

    def _await_driver(self) -> None:
        """Block until the driver has answered the last STATE frame, sending it again every ``sync_stall_s``."""
        cell, wait = self._cell, self._driver_wait
        started = time.monotonic()
        wait.begin(started)
        while not self._stop.is_set() and not cell.answered():
            now = time.monotonic()
            fd = cell.peer.fileno()
            if fd is None:  # the network is down (fault injection): nobody can answer, so waiting is no stall
                wait.restart(now)
                time.sleep(0.005)
                continue
            if wait.overdue(now):
                if wait.stall_began:
                    self.get_logger().warn(f'the arm driver has not answered for {now - wait.stalled_since:.1f} s: '
                                           f'simulated time stands still at {cell.time_s:.3f} s until it does')
                cell.peer.resend()
            with contextlib.suppress(OSError):
                select.select([fd], [], [], min(wait.remaining(now), 0.005))
        self._ended(wait, 'the arm driver')
        self._waited['driver'] += time.monotonic() - started

    def _await_frame(self, snapshot: Snapshot, *, until_answered: bool = False) -> None:
        """Block until the tracker's estimates of this frame came (and the plan made from its puck), or give it up.

        A frame unanswered for ``sync_stall_s`` is one the tracker saw nothing in (or dropped): it is
        counted (``frames_unanswered``) and play goes on. ``until_answered``: the tracker is starting,
        the frame is sent again every ``sync_stall_s`` until it answers.
        """
        stamp = round(snapshot.time_s * 1e9)
        wait = self._frame_wait
        started = time.monotonic()
        wait.begin(started)
        plan_wait_s = self._config['sync_plan_wait_s']
        tracked_at = math.inf  # when the tracker's answer came, and the plan is what is awaited
        with self._answers:
            while not self._stop.is_set() and not self._frame_answered(stamp):
                now = time.monotonic()
                if tracked_at == math.inf and max(self._tracked_ns.values()) >= stamp:
                    tracked_at = now
                if now - tracked_at >= plan_wait_s:
                    self._plans_missed += 1
                    break
                if wait.overdue(now):
                    if not until_answered:
                        break
                    self._publish_frame(snapshot)
                self._answers.wait(timeout=min(wait.remaining(now), plan_wait_s - (now - tracked_at)) + 1e-3)
        wait.end(time.monotonic())
        self._waited['tracker'] += time.monotonic() - started

    def _frame_answered(self, stamp: int) -> bool:
        """(Under the lock.) The tracker answered ``stamp``, and if it saw the puck a plan came after."""
        tracked = self._tracked_ns
        if max(tracked.values()) < stamp:
            return False
        if not self._config['sync_on_plans'] or tracked['puck'] < stamp or not self._plans:
            return True
        return self._plan_ns >= stamp

    def _ended(self, wait: AnswerWait, who: str) -> None:
        stalled = wait.end(time.monotonic())
        if stalled is not None:
            self.get_logger().info(f'{who} answered after {stalled:.1f} s; simulated time goes on')

    def _await_enabled(self) -> None:
        """In synchronous time the game waits for the arm: the driver enabled before the next period."""
        if self._enable is None:
            self.arm_enabled = True  # nobody enables it: play with the arm holding
            return
        while not self._stop.is_set() and not self.arm_enabled:
            self._keep_enabled()
            time.sleep(0.002)

    def _keep_enabled(self) -> None:
        """Ask the driver to follow commands once it answers (again in a second if it refused)."""
        if self.arm_enabled or self._enable is None or self._cell.peer.answered_time_us is None:
            return
        call, now = self._enable_call, time.monotonic()
        if call is None:
            if now >= self._enable_next_s and self._enable.service_is_ready():
                self._enable_call = self._enable.call_async(Trigger.Request())
                self._enable_next_s = now + self._config['arm_enable_answer_s']
            return
        if not call.done():
            if now >= self._enable_next_s:  # enabling is idempotent: asking again is safe, waiting on could be forever
                self._enable.remove_pending_request(call)
                self._enable_call = None
                self.get_logger().warn(f"no answer from {self._enable.srv_name} in {self._config['arm_enable_answer_s']:g} s; "
                                       'asking again')
            return
        self._enable_call = None
        result = call.result()
        if result is not None and result.success:
            self.arm_enabled = True
            self.get_logger().info(f"arm enabled at {self._cell.time_s:.3f} s: {result.message}")
        else:
            self._enable_next_s = now + 1.0
            self.get_logger().warn(f"the arm driver refused to enable: {result.message if result else 'no answer'}; "
                                   'asking again in 1 s')

    # -- publishing --------------------------------------------------------------------------------------
    def _on_event(self, event: GameEvent) -> None:
        self._sim_events_pub.publish(codecs.envelope_to_msg(event))
        if event.kind is GameEventKind.GOAL:
            self._score = dict(self._cell.rules.score)
        text = f'{event.kind.value} at ({event.x:.3f}, {event.y:.3f}) m: {event.detail}'
        if event.kind in (GameEventKind.OFF_TABLE, GameEventKind.STUCK):
            self.get_logger().warn(text)
        else:
            self.get_logger().info(text)

    def _publish_intents(self) -> None:
        intents = self._cell.person.intents
        for intent in intents[self._intents_sent:]:
            self._intent_pub.publish(codecs.envelope_to_msg(intent))
        self._intents_sent = len(intents)

    def _publish_frame(self, snapshot: Snapshot) -> None:
        stamp_ns = round(snapshot.time_s * 1e9)
        stamp = codecs.stamp_to_msg(stamp_ns)
        self._clock_pub.publish(ClockMsg(clock=stamp))
        for name, state in (('puck', snapshot.puck), ('robot_paddle', snapshot.robot_paddle),
                            ('person_paddle', snapshot.person_paddle)):
            if state is not None:
                self._truth_pubs[name].publish(codecs.object_state_to_msg(ObjectState(
                    stamp_ns=stamp_ns, frame_id=frames.TABLE, object_name=name, x=state.x, y=state.y,
                    vx=state.vx, vy=state.vy)))
        joints = JointState(name=list(self._cell.humanoid.joint_names), position=snapshot.joints_q.tolist(),
                            velocity=snapshot.joints_qd.tolist())
        joints.header.stamp = stamp
        self._joints_pub.publish(joints)
        if not self._config['publish_images']:
            return
        frame = self._cell.render(snapshot)
        image = Image(height=frame.shape[0], width=frame.shape[1], encoding='bgr8', step=frame.shape[1] * 3)
        image.header.stamp = stamp
        image.header.frame_id = _CAMERA_FRAME
        image.data.frombytes(frame.data)
        self._camera_info.header.stamp = stamp
        self._info_pub.publish(self._camera_info)
        self._image_pub.publish(image)
        self._frames_published += 1

    # -- reporting ---------------------------------------------------------------------------------------
    def _figures(self) -> dict[str, object]:
        cell = self._cell
        record = cell.record
        shots = cell.shots()
        return {'sim_time_s': f'{cell.time_s:.3f}', 'score_robot': self._score[ROBOT], 'score_person': self._score[PERSON],
                'serves': record.events['served'], 'goals': record.events['goal'], 'stuck': record.events['stuck'],
                'off_table': record.events['off_table'], 'shots_straight': shots['straight_shot'],
                'shots_bank': shots['bank_shot'], 'pushes': shots['slow_puck'],
                'robot_blocks': record.robot_touches['block'], 'robot_returns': record.robot_touches['return'],
                'person_touches': record.person_touches, 'camera_frames': self._frames_published,
                'frames_unanswered': self._frame_wait.stalls, 'frames_without_plan': self._plans_missed,
                'driver_stalls': self._driver_wait.stalls, 'arm_enabled': self.arm_enabled,
                'pucks_put': self._put_counts['put'], 'puts_refused': self._put_counts['refused'],
                'last_refusal': self._last_refusal or '-',
                'waited_driver_s': f"{self._waited['driver']:.1f}", 'waited_tracker_s': f"{self._waited['tracker']:.1f}",
                'setpoints_applied': cell.controller.setpoints_applied, 'watchdog_tripped': cell.controller.watchdog_tripped}

    def _log_progress(self) -> None:
        cell = self._cell
        wall = time.monotonic() - self._wall_start
        shots: Counter[str] = cell.shots()
        self.get_logger().info(
            f'sim time {cell.time_s:.1f} s ({cell.time_s / wall:.2f}x real time), robot {self._score[ROBOT]} - person '
            f"{self._score[PERSON]}, person's shots {shots['straight_shot']} straight {shots['bank_shot']} bank, "
            f"robot blocks {cell.record.robot_touches['block']} returns {cell.record.robot_touches['return']}, "
            f'frames unanswered {self._frame_wait.stalls}, without a plan {self._plans_missed}; '
            f'waited {self._waited["driver"]:.1f} s for the driver, '
            f'{self._waited["tracker"]:.1f} s for vision and plans in {wall:.1f} s')

    def _health(self) -> Health:
        values = self._figures()
        if self._driver_wait.stalled_since is not None:
            return Health(level=Level.WARN, values=values, message=(
                f'synchronous time stands still: the arm driver has not answered for '
                f'{time.monotonic() - self._driver_wait.stalled_since:.1f} s'))
        if self._cell.peer.answered_time_us is None:
            return Health(level=Level.WARN, values=values, message='no arm driver has answered the joint controller yet')
        return Health(level=Level.OK, values=values, message='simulating')


def _config_file(config: dict, name: str) -> Path:
    try:
        return resolve_config_path(config[name])
    except ConfigNotFound as error:
        raise ParameterError(f"parameter '{name}': {error}") from None


def main() -> None:
    sys.exit(run_node(HockeySimNode, name='hockey_sim'))
