"""The simulated air hockey cell: physics, rules, joint controller, head camera and person, one controller period at a time.

One period is one STATE frame of the humanoid's joint controller (2 ms, 500 Hz) and two 1 ms physics
steps. The controller emulator speaks the real protocol on an emulated peer, so ``arm_driver`` drives
this arm as it will drive the real one; the scripted person plays the far end from the true puck (a
person's eyes, with a person's delay). The camera's frames fall on whole milliseconds nearest 60 Hz
(16 or 17 ms apart): the physics step in which a frame is due is split there, and the frame shows
the scene at that instant.

The rules (:class:`~lfo_sim_bridge.hockey.rules.HockeyRules`) judge the true puck at every period and
decide the serves; while the puck is out of play (between a goal and the next serve) it is parked
beside the table at rest, not in the images and not seen by the person, and the server's puck is
put down where the SERVED event says. Ground truth is kept for tests and reports: the person's
shots, the robot paddle's touches (blocks of pucks coming at its goal, returns of slow ones).

Drills (``RulesParams(serves=False)``): :meth:`SimulatedHockeyCell.put_puck` puts the puck down at rest where
asked, or refuses a place it cannot be (not finite, off the table or into a rim, under a paddle), saying why.

Lockstep: :meth:`SimulatedHockeyCell.answered` says whether the driver has answered the last STATE
frame (its SETPOINTS carry that frame's time); a synchronous simulator steps only once it has, so a
run is the seed's however busy the machine. Nothing here knows about ROS or wall time.
"""

from __future__ import annotations

import math
from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from lfo_msgs_py.values import GameEvent, GameEventKind
from lfo_primitives_ros.devices.framing import FrameDecoder
from lfo_primitives_ros.hockey.arm_protocol import ARM_FORMAT, STATE_PERIOD_S, ControllerState, JointSetpoints
from lfo_primitives_ros.hockey.humanoid import Humanoid
from lfo_primitives_ros.hockey.kinematics import ArmKinematics
from lfo_primitives_ros.hockey.table import Table
from lfo_sim_bridge.device_link import EmulatedPeer, PeerTap
from lfo_sim_bridge.hockey.joint_controller import JointControllerEmulator
from lfo_sim_bridge.hockey.person import PersonParams, ScriptedPerson
from lfo_sim_bridge.hockey.physics import TIMESTEP_S, Contact, HockeyPhysics, PaddleState, PhysicsNoise, PuckState
from lfo_sim_bridge.hockey.render import HeadCamera
from lfo_sim_bridge.hockey.rules import HockeyRules, RulesParams

__all__ = ['CellParams', 'PlayRecord', 'SimulatedHockeyCell', 'Snapshot', 'hand_aside']

_QUIET_SPEED_MARGIN = 0.05
_QUIET_MARGIN_M = 0.01
"""What the puck may gain in speed (m/s: the table's noise, a touch of a mallet at rest) and in distance over a
frame beyond its speed's reach, when :meth:`SimulatedHockeyCell.quiet_periods` bounds where it can go."""


@dataclass(frozen=True, kw_only=True)
class CellParams:
    rules: RulesParams = field(default_factory=RulesParams)
    person: PersonParams = field(default_factory=PersonParams)
    noise: PhysicsNoise | None = None
    """None: the table file's noise."""
    camera_rate_hz: float = 60.0
    head_start: tuple[float, float] = (0.0, 0.9)
    """Head pan and tilt at power-up (rad): the camera's nominal pose, all six markers in view."""
    person_plays: bool = True
    """False: the person's hand rests (``person_hand``; the robot plays alone)."""
    person_hand: tuple[float, float] | None = None
    """Where the resting hand holds the person's mallet (m); None: in front of their goal."""
    block_speed: float = 0.2
    """A robot paddle touch of a puck coming at the robot's goal faster than this (m/s) is a block, else a return."""
    keep_contacts: bool = False
    """Keep every impact in :attr:`PlayRecord.contacts` (a game's report tallies shots and saves from them)."""

    def __post_init__(self) -> None:
        if not 1.0 <= self.camera_rate_hz <= 1.0 / TIMESTEP_S / 2:
            raise ValueError(f'camera_rate_hz must be in [1, {1.0 / TIMESTEP_S / 2:g}] Hz, not {self.camera_rate_hz}')


def hand_aside(table: Table) -> tuple[float, float]:
    """Where a resting person's mallet is out of the way of shots at their goal (drills): a corner at their end."""
    return table.length / 2 - 0.1, table.width / 2 - 0.12


@dataclass(frozen=True, slots=True)
class Snapshot:
    """The scene when a camera frame is taken: the truth the image shows (puck None: out of play)."""

    time_s: float
    joints_q: np.ndarray
    joints_qd: np.ndarray
    puck: PuckState | None
    robot_paddle: PaddleState
    person_paddle: PaddleState


@dataclass
class PlayRecord:
    """What happened, from ground truth: the figures a game report gives."""

    events: Counter[str] = field(default_factory=Counter)
    robot_touches: Counter[str] = field(default_factory=Counter)
    """``block`` (the puck came at the robot's goal) or ``return`` (a slow puck sent on)."""
    person_touches: int = 0
    rim_hits: int = 0
    contacts: list[Contact] = field(default_factory=list)
    """Every impact of the puck, in order (kept only with ``CellParams.keep_contacts``)."""


class _LockstepPeer(PeerTap):
    """The controller's peer, watched: which STATE frame went out last and which one the driver last answered.

    It passes every byte through unchanged; it only reads the frames' fields (the protocol's
    ``answers`` is the answered STATE's ``time_us``) and keeps the last STATE to send it again.
    """

    def __init__(self, peer: EmulatedPeer) -> None:
        super().__init__(peer)
        self._sent = FrameDecoder(ARM_FORMAT, datagrams=True)
        self._received = FrameDecoder(ARM_FORMAT, datagrams=True)
        self.last_state: bytes = b''
        self.sent_time_us: int | None = None
        self.answered_time_us: int | None = None
        self._pending: list[bytes] = []
        self.enabled = False
        """Whether the driver's last SETPOINTS asked the controller to track (its agent mode)."""

    def poll(self) -> None:
        """Take what the driver sent, to see what it answered; the controller reads it next."""
        data = self.peer.read()
        if data:
            self._pending.append(data)
            for frame in self._received.feed(data):
                if isinstance(frame, JointSetpoints):
                    self.answered_time_us, self.enabled = frame.answers, frame.enable

    def read(self) -> bytes:
        self.poll()
        data, self._pending = b''.join(self._pending), []
        return data

    def write(self, data: bytes) -> None:
        for frame in self._sent.feed(data):
            if isinstance(frame, ControllerState):
                self.last_state, self.sent_time_us = data, frame.time_us
        self.peer.write(data)

    def resend(self) -> None:
        """Send the last STATE frame again (the driver may have opened its link after it went out)."""
        if self.last_state:
            self.peer.write(self.last_state)


class SimulatedHockeyCell:
    """The cell; with ``urdf`` None and no peer, the robot plays with a mallet on planar servos instead of the
    humanoid's arm (:meth:`HockeyPhysics.set_robot_paddle_target`; the harness's fast, kinematic plant)."""

    def __init__(self, table: Table, urdf: str | Path | None, peer: EmulatedPeer | None, *, camera: HeadCamera | None,
                 params: CellParams | None = None, seed: int = 0) -> None:
        if (urdf is None) != (peer is None):
            raise ValueError('the humanoid (urdf) needs its joint controller\'s peer, and a mallet none')
        self.table = table
        self.params = p = params or CellParams()
        self.physics = HockeyPhysics(table, urdf=urdf, noise=p.noise, seed=seed, robot_mallet=urdf is None)
        self.controller: JointControllerEmulator | None = None
        if peer is not None:
            self.humanoid: Humanoid = self.physics.humanoid  # type: ignore[assignment]  # urdf given: never None
            kinematics = ArmKinematics(self.humanoid)
            q = np.zeros(len(self.humanoid.joint_names))
            q[self.humanoid.index(kinematics.limits.names)] = kinematics.rest
            q[self.humanoid.index(('head_pan', 'head_tilt'))] = p.head_start
            self.physics.set_joint_positions(q)
            self.peer = _LockstepPeer(peer)
            self.controller = JointControllerEmulator(self.peer, self.physics)
        if not p.person_plays and p.person_hand is not None:
            self.physics.set_person_paddle_target(*p.person_hand)
        self.rules = HockeyRules(table, p.rules)
        self.person = ScriptedPerson(table, params=p.person, seed=seed + 1)
        self.camera = camera
        self.period_s = STATE_PERIOD_S
        self._steps_per_period = round(self.period_s / TIMESTEP_S)
        self.periods = 0
        self.frames = 0
        self.record = PlayRecord()
        self._park = (-(table.length / 2 + 0.3), 0.0)
        self.physics.place_puck(*self._park)

    @property
    def time_s(self) -> float:
        return self.physics.time_s

    @property
    def puck_in_play(self) -> bool:
        return self.rules.in_play

    def answered(self) -> bool:
        """Whether the driver has answered the last STATE frame sent (reads what it sent; applies nothing yet)."""
        self.peer.poll()
        sent = self.peer.sent_time_us
        return sent is not None and self.peer.answered_time_us == sent

    def _frame_step(self) -> int:
        """The physics step (ms since start) of the next camera frame: the whole millisecond nearest its time."""
        return round((self.frames + 1) / self.params.camera_rate_hz / TIMESTEP_S)

    def step(self) -> tuple[list[GameEvent], Snapshot | None]:
        """One controller period: the driver's set-points applied, STATE sent, the person and physics advanced.

        Returns the period's game events and, when a camera frame fell in it, the scene it shows.
        """
        physics = self.physics
        if self.controller is not None:
            self.controller.step(physics.time_s)
        if self.params.person_plays:
            puck = physics.puck() if self.rules.in_play else None
            hand = self.person.act(physics.time_s, puck, physics.person_paddle())
            physics.set_person_paddle_target(hand.x, hand.y, hand.vx, hand.vy)
        snapshot = None
        start = self.periods * self._steps_per_period
        frame_step = self._frame_step()
        if frame_step <= start + self._steps_per_period:
            physics.step((frame_step - start) * TIMESTEP_S)
            self.frames += 1
            snapshot = self.snapshot()
            physics.step((start + self._steps_per_period - frame_step) * TIMESTEP_S)
        else:
            physics.step(self.period_s)
        self.periods += 1
        self._record(physics.contacts_since_last())
        return self._judge(), snapshot

    def quiet_periods(self, until_s: float) -> int:
        """How many periods :meth:`step_quietly` may take now, ending no later than ``until_s``: those up to and
        including the next camera frame's, if nothing could happen in them that :meth:`step` would show before
        the frame (no joint controller to answer, nobody at the far end, the rules quiet for the puck as far as
        it can go); 0 if not."""
        if self.controller is not None or self.params.person_plays:
            return 0
        start = self.periods * self._steps_per_period
        periods = -(-(self._frame_step() - start) // self._steps_per_period)
        duration = periods * self.period_s
        if periods < 2 or self.time_s + duration > until_s:
            return 0
        puck = self.physics.puck()
        reach = (math.hypot(puck.vx, puck.vy) + _QUIET_SPEED_MARGIN) * duration + _QUIET_MARGIN_M
        return periods if self.rules.quiet(puck, reach, self.time_s + duration) else 0

    def step_quietly(self, periods: int) -> tuple[list[GameEvent], Snapshot]:
        """:meth:`quiet_periods` periods at once, the last one the camera frame's: what as many :meth:`step` calls do
        (the physics in bulk, the rules judging once at the end, where they find what they would have before)."""
        physics, per = self.physics, self._steps_per_period
        start = self.periods * per
        frame_step = self._frame_step()
        physics.step((frame_step - start) * TIMESTEP_S)
        self.frames += 1
        snapshot = self.snapshot()
        physics.step((start + periods * per - frame_step) * TIMESTEP_S)
        self.periods += periods
        self._record(physics.contacts_since_last())
        return self._judge(), snapshot

    def snapshot(self) -> Snapshot:
        """The scene now, as a camera frame would show it."""
        physics = self.physics
        q, qd = physics.joint_state()
        return Snapshot(time_s=physics.time_s, joints_q=q, joints_qd=qd,
                        puck=physics.puck() if self.rules.in_play else None,
                        robot_paddle=physics.robot_paddle(), person_paddle=physics.person_paddle())

    def put_puck(self, x: float, y: float) -> list[GameEvent]:
        """A drill's puck put down at rest at (x, y) now, in play (its SERVED event); ValueError saying why not.

        Refused: a game's serves are the rules' (only ``serves=False`` puts), a place that is not finite, one
        where the puck would be off the table or in a rim, or under either paddle (the contact would
        throw it off at once).
        """
        table = self.table
        if self.rules.params.serves:
            raise ValueError('the puck is put down only in drills (nobody serves); in a game the rules serve it')
        if not (math.isfinite(x) and math.isfinite(y)):
            raise ValueError(f'the place ({x}, {y}) is not finite')
        r = table.puck_radius
        if abs(x) > table.length / 2 - r or abs(y) > table.width / 2 - r:
            raise ValueError(f'({x:.3f}, {y:.3f}) m is not on the table clear of the rims '
                             f'(|x| <= {table.length / 2 - r:.3f}, |y| <= {table.width / 2 - r:.3f} m)')
        for name, paddle in (('robot', self.physics.robot_paddle()), ('person', self.physics.person_paddle())):
            if math.hypot(x - paddle.x, y - paddle.y) < r + table.mallet_radius:
                raise ValueError(f"({x:.3f}, {y:.3f}) m is under the {name}'s paddle at ({paddle.x:.3f}, {paddle.y:.3f}) m")
        events = self.rules.put(self.time_s, x, y)
        self.physics.place_puck(x, y)
        for event in events:
            self.record.events[event.kind.value] += 1
        return events

    def render(self, snapshot: Snapshot) -> np.ndarray:
        """The head camera's image of a snapshot (bgr8; the array is reused by the next call)."""
        if self.camera is None:
            raise RuntimeError('this cell has no camera')
        return self.camera.render(snapshot.joints_q, snapshot.puck, snapshot.robot_paddle, snapshot.person_paddle,
                                  snapshot.time_s)

    def _judge(self) -> list[GameEvent]:
        physics = self.physics
        events = self.rules.update(physics.time_s, physics.puck())
        for event in events:
            self.record.events[event.kind.value] += 1
            if event.kind is GameEventKind.SERVED:
                physics.place_puck(event.x, event.y)
            elif event.kind in (GameEventKind.GOAL, GameEventKind.OFF_TABLE, GameEventKind.STUCK):
                physics.place_puck(*self._park)  # out of play: in the scorer's hand, off the table
        self.person.game = self.rules.game
        return events

    def _record(self, contacts: list[Contact]) -> None:
        record = self.record
        if self.params.keep_contacts:
            record.contacts.extend(contacts)
        for contact in contacts:
            if contact.kind == 'robot_paddle':
                coming = -contact.velocity_in[0] > self.params.block_speed
                record.robot_touches['block' if coming else 'return'] += 1
            elif contact.kind == 'person_paddle':
                record.person_touches += 1
            else:
                record.rim_hits += 1

    def shots(self) -> Counter[str]:
        """The person's strikes taken, by kind (ground truth; their intents also count the ones given up)."""
        return Counter(shot.kind for shot in self.person.shots)
