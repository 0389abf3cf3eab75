"""The arm driver's logic: paddle commands to joint set-points, and every safety rule of the humanoid's arm.

This is the code that drives the real arm; ``arm_driver`` only moves bytes and messages. It answers
every STATE frame of the joint controller (500 Hz, the controller's clock) with one SETPOINTS frame,
and keeps these promises whatever it is sent:

- Every joint set-point stays inside 95 % of the joint's position range, and the set-points' velocity
  and acceleration stay inside the joint's limits: each tick the set-point moves towards the inverse
  kinematics of the paddle's reference by at most what those limits allow, braking early enough for
  the position limits (:func:`track`). A step that would violate them is never sent. Where the
  path turns more sharply than the joints can follow, the joint rates are chosen within those limits
  to keep the paddle flat on its plane first and to brake it on the table second (a bounded least
  squares on the paddle's task Jacobian): the paddle is late on its path, it never lifts or tilts.
  The reference's acceleration is bounded by what the arm's joints give the paddle where it is
  (:meth:`ArmDriverCore._paddle_acceleration`), so this happens rarely.
- The paddle's reference stays in the robot's half, clear of the rims by the paddle's radius, and in
  the part of it the arm reaches with the paddle flat (:class:`~lfo_primitives_ros.hockey.kinematics.
  Reachability`); a target outside is moved to its nearest point and counted. The reference itself
  moves within a paddle speed and acceleration, and towards the reachable workspace's edges only as
  fast as it can stop there braking gently (``edge_braking``): the arm is folded or stretched there,
  and could not stop the paddle at the edge as sharply as the reference does in the middle.
- Bad commands (non-finite, empty, too many points, times not increasing, positions or speeds no
  table has) are rejected and counted; the last valid command stays.
- Nothing moves until enabled: the driver starts in hold (the controller holds the arm). Enabled
  with the paddle off the table, it first homes: a straight joint-space line (or two, by way of the
  rest posture lifted) to the rest posture within every joint's limits, refused if the paddle would
  pass through the table (:meth:`ArmDriverCore.enable`). In agent
  mode no valid command for ``command_timeout_s`` brings the paddle to a stop within the limits;
  ``stop()`` does the same and then returns to hold.
- A lost link drops to hold; when frames come back the driver stays in hold until enabled again.
  If the controller reports it held the arm itself (its watchdog), the driver starts again from
  where the arm is, so no set-point jumps.

Time is the controller's clock from its STATE frames, so the loop behaves identically in real time and
in a simulation that runs faster or slower than real time.
"""

from __future__ import annotations

import bisect
import enum
import itertools
import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from scipy.optimize import lsq_linear

from lfo_msgs_py.values import PaddlePoint
from lfo_primitives_ros.hockey.arm_protocol import (
    JOINTS,
    ControllerFlags,
    ControllerState,
    JointSetpoints,
    encode_setpoints,
)
from lfo_primitives_ros.hockey.humanoid import ARM_JOINTS, HEAD_JOINTS, Humanoid
from lfo_primitives_ros.hockey.kinematics import ArmKinematics, PaddleState, Reachability

__all__ = ['ArmDriverCore', 'ArmDriverParams', 'Mode', 'PaddleTrajectory', 'Workspace', 'track']

_HOLDING = int(ControllerFlags.HOLDING)
_FAULT = int(ControllerFlags.FAULT)
_LARGEST_POSITION_M = 10.0
"""A command point further than this from the table's centre is no mistake of aim but a broken sender."""
_LARGEST_SPEED = 50.0
_WIRE_MARGIN = 1e-3
_AT_REST = 1e-4
"""Joint (rad/s) and paddle (m/s) speeds below which a stopping arm is handed to the controller's hold."""
_FLAT_GAIN = 0.5
"""The share of the paddle's height and tilt error a task-space step takes back per controller period."""
_FLAT_WEIGHT = 30.0
"""How much more holding the paddle on its plane counts than following its path, when not both can be had."""
_TILT_LEVER_M = 0.1
"""A tilt rate (rad/s) counts as the rim of the paddle's handle moving (m/s) at this distance."""
_SETTLE = 0.001
"""The weight (m/s per rad/s) of every joint's pull towards rest while braking flat: it only settles the spare joints."""
_PINV_DAMPING = 1e-8 * np.eye(5)
_PLANAR = np.eye(5)[:, :2]
_CAPACITY = 0.6
"""The share of the arm's joint acceleration limits the paddle's reference may ask for in any direction."""
_MOST_AHEAD = 4.0
"""How many of its steps the paddle's reference may be carried ahead in one tick while the joints brake."""
_IN_PLAY_HEIGHT_M = 5e-3
_IN_PLAY_TILT_RAD = math.radians(2.0)
"""A paddle this near its plane and this close to flat is on the table: tracking can start there without homing."""
_HOMING_CHECKS = 50
"""Postures along the homing line at which the paddle is checked to stay out of the table."""


class Mode(enum.Enum):
    HOLD = 'hold'
    HOMING = 'homing'
    """Enabled off the table: moving in joint space to the rest posture, then agent."""
    AGENT = 'agent'
    STOPPING = 'stopping'


@dataclass(frozen=True, kw_only=True)
class ArmDriverParams:
    table_length_m: float = 1.948
    table_width_m: float = 1.038
    paddle_radius_m: float = 0.04815
    rim_clearance_m: float = 0.005
    """Kept between the paddle's edge and a rim (and the centre line), beyond its radius."""
    command_timeout_s: float = 0.1
    max_paddle_speed: float = 1.5
    """Of the paddle's reference along each table axis (m/s): what the arm follows within its joint limits."""
    max_paddle_acceleration: float = 8.0
    edge_braking: float = 3.0
    """The deceleration (m/s^2, per axis) the paddle's reference keeps in hand towards the reachable workspace's
    edges: the arm is folded or stretched there, and brakes the paddle less sharply than in the middle."""
    limit_fraction: float = 0.95
    """Joint set-points stay inside this fraction of each position range."""
    tracking_posture_gain: float = 0.0005
    """Per tick, how far the arm's spare joints move towards the middle of their ranges while tracking."""
    max_points: int = 1000
    max_horizon_s: float = 10.0
    """The latest time_from_start a command may have."""
    reach_spacing_m: float = 0.02
    """The grid on which the reachable workspace is mapped at start-up."""
    head_pan_limits: tuple[float, float] = (-0.6, 0.6)
    head_tilt_limits: tuple[float, float] = (0.5, 1.2)
    """Where at least four of the table's six markers stay in the head camera's view (measured with the camera
    model; tilt positive looks down, pan positive to the robot's left): the tracker needs four for its homography."""

    def __post_init__(self) -> None:
        for name, value in vars(self).items():
            values = value if isinstance(value, tuple) else (value,)
            if not all(math.isfinite(v) and v > 0 for v in values) and not name.startswith('head_'):
                raise ValueError(f'{name} must be positive and finite, got {value}')
        for name in ('head_pan_limits', 'head_tilt_limits'):
            low, high = getattr(self, name)
            if not (math.isfinite(low) and math.isfinite(high) and low < high):
                raise ValueError(f'{name} must be [low, high] with low < high, got {[low, high]}')
        if not 0 < self.limit_fraction <= 1:
            raise ValueError(f'limit_fraction must be in (0, 1], got {self.limit_fraction}')


@dataclass(frozen=True, slots=True)
class PaddleTrajectory:
    """A paddle command in the table frame: points at ``times`` (s from its start) with positions and velocities (n x 2)."""

    times: np.ndarray
    positions: np.ndarray
    velocities: np.ndarray

    @classmethod
    def from_points(cls, points: Sequence[PaddlePoint]) -> PaddleTrajectory:
        """The command of a player's points (:class:`lfo_msgs_py.values.PaddlePoint`, times from the command's start)."""
        return cls(np.array([p.time_s for p in points]), np.array([[p.x, p.y] for p in points]),
                   np.array([[p.vx, p.vy] for p in points]))


class Workspace:
    """Where the paddle may go: the robot's half clear of rims and centre line, as far as the arm reaches it flat."""

    def __init__(self, params: ArmDriverParams, kinematics: ArmKinematics, reachability: Reachability | None = None) -> None:
        margin = params.paddle_radius_m + params.rim_clearance_m
        self.x_range = (-params.table_length_m / 2 + margin, -margin)
        self.y_range = (-params.table_width_m / 2 + margin, params.table_width_m / 2 - margin)
        self.reachability = reachability or Reachability.compute(kinematics, self.x_range, self.y_range,
                                                                 params.reach_spacing_m)

    def clamp(self, x: float, y: float) -> tuple[float, float, bool]:
        """The nearest allowed point, and whether (x, y) had to be moved to it."""
        cx = min(max(x, self.x_range[0]), self.x_range[1])
        cy = min(max(y, self.y_range[0]), self.y_range[1])
        rx, ry, moved = self.reachability.clamp(cx, cy)
        return rx, ry, moved or cx != x or cy != y


def track(position: float, velocity: float, target: float, target_velocity: float, dt: float, *,
          max_velocity: float, max_acceleration: float, lower: float | None = None, upper: float | None = None,
          braking: float | None = None) -> tuple[float, float]:
    """One step of ``dt`` of one axis towards a moving target within velocity and acceleration limits: (position, velocity).

    The step follows the target exactly when the limits allow it; otherwise it closes on it no faster
    than it can still stop there, so it does not overshoot. With ``lower``/``upper`` the velocity also
    stays below what can still brake to a stop (one step late included) before those bounds, so the
    position never passes them whatever the target does; ``braking`` (default ``max_acceleration``) is
    the deceleration that stop assumes. Plain floats, one axis per call: this runs every axis of the
    paddle and the head at 500 Hz, where numpy's cost per call on two values is several times the arithmetic.
    """
    error = target - position
    distance = abs(error)
    approach = math.copysign(min(distance / dt, math.sqrt(2.0 * max_acceleration * distance)), error) if error else 0.0
    wanted = min(max(target_velocity + approach, -max_velocity), max_velocity)
    step = max_acceleration * dt
    wanted = min(max(wanted, velocity - step), velocity + step)
    if lower is not None and upper is not None:
        brake = max_acceleration if braking is None else braking
        wanted = min(max(wanted, -_stopping_speed(max(position - lower, 0.0), brake, dt)),
                     _stopping_speed(max(upper - position, 0.0), brake, dt))
    return position + wanted * dt, wanted


def _stopping_speed(room: float, braking: float, dt: float) -> float:
    """The fastest v with v dt + v^2 / (2 a) <= room: it stops in ``room`` even if the next step is still at v."""
    return braking * (math.sqrt(dt * dt + 2.0 * room / braking) - dt)


def _short_of(position: float, candidate: float, end: float, braking: float, dt: float) -> float:
    """``candidate`` (one axis, one tick on from ``position``), slowed if it would move towards ``end`` faster than
    it can still stop there."""
    towards = (end > position) - (end < position)
    rate = (candidate - position) / dt
    most = _stopping_speed(abs(end - position), braking, dt)
    return position + (towards * most if rate * towards > most else rate) * dt


class _Sampler:
    """The target of a paddle command at a time: cubic Hermite through its points, from where the reference was.

    Plain floats (every tick samples it, on two values)."""

    def __init__(self, times: list[float], positions: list[list[float]], velocities: list[list[float]], start_s: float,
                 position: list[float], velocity: list[float]) -> None:
        self.start_s = start_s
        first = times[0] > 0
        self.times = [0.0, *times] if first else times
        self.positions = [position, *positions] if first else positions
        self.velocities = [velocity, *velocities] if first else velocities

    def sample(self, time_s: float) -> tuple[float, float, float, float]:
        """Position (x, y) and velocity (vx, vy) of the target."""
        t = time_s - self.start_s
        times = self.times
        if t >= times[-1]:
            x, y = self.positions[-1]
            return x, y, 0.0, 0.0
        i = max(0, bisect.bisect_right(times, t) - 1)
        h = times[i + 1] - times[i]
        s = (t - times[i]) / h
        (x0, y0), (x1, y1) = self.positions[i], self.positions[i + 1]
        (u0, w0), (u1, w1) = self.velocities[i], self.velocities[i + 1]
        u0, w0, u1, w1 = u0 * h, w0 * h, u1 * h, w1 * h
        s2, s3 = s * s, s * s * s
        a, b, c, d = 2 * s3 - 3 * s2 + 1, s3 - 2 * s2 + s, -2 * s3 + 3 * s2, s3 - s2
        da, db, dc, dd = 6 * s2 - 6 * s, 3 * s2 - 4 * s + 1, -6 * s2 + 6 * s, 3 * s2 - 2 * s
        return (a * x0 + b * u0 + c * x1 + d * u1, a * y0 + b * w0 + c * y1 + d * w1,
                (da * x0 + db * u0 + dc * x1 + dd * u1) / h, (da * y0 + db * w0 + dc * y1 + dd * w1) / h)

    def stop_point(self, time_s: float) -> list[float] | None:
        """Where the command ends at rest, once its last segment has begun (None before)."""
        t = time_s - self.start_s
        return self.positions[-1] if len(self.times) < 2 or t >= self.times[-2] else None


class ArmDriverCore:
    """Feed it every STATE frame and every command; send what :meth:`on_state` returns to the controller."""

    def __init__(self, humanoid: Humanoid, params: ArmDriverParams | None = None, *,
                 kinematics: ArmKinematics | None = None, reachability: Reachability | None = None) -> None:
        self.params = p = params or ArmDriverParams()
        self.humanoid = humanoid
        self.kinematics = kinematics or ArmKinematics(humanoid)
        self.workspace = Workspace(p, self.kinematics, reachability)
        if tuple(humanoid.joint_names) != JOINTS:
            raise ValueError(f'the protocol orders the joints {JOINTS}, the model {humanoid.joint_names}')
        self._arm = humanoid.index(ARM_JOINTS)
        self._head = humanoid.index(HEAD_JOINTS)
        every = humanoid.limits(JOINTS)
        self.limits = every.shrunk(p.limit_fraction)
        """Of every joint (protocol order): positions at 95 %, velocity and acceleration as the model's."""
        # Set-points go out as float32: a hair inside the limits, so rounding cannot take one past them.
        self._velocity = self.limits.velocity * (1 - _WIRE_MARGIN)
        self._acceleration = self.limits.acceleration * (1 - _WIRE_MARGIN)
        head_lower, head_upper = self.limits.lower[self._head], self.limits.upper[self._head]
        self._head_lower = np.maximum(head_lower, [p.head_pan_limits[0], p.head_tilt_limits[0]])
        self._head_upper = np.minimum(head_upper, [p.head_pan_limits[1], p.head_tilt_limits[1]])
        self._head_origin = humanoid.frame_poses(humanoid.configuration({}), ['head_pan_link'])['head_pan_link'][1]
        self._edges = self.workspace.reachability.bounds()
        """x_min, x_max, y_min, y_max of the reach: the paddle's reference brakes for them."""
        self.mode = Mode.HOLD
        self.time_s = 0.0
        self._last_time_us: int | None = None
        self._seq = 0
        self.q = np.zeros(len(JOINTS))
        """Measured joints (protocol order)."""
        self.qd = np.zeros(len(JOINTS))
        self.flags = ControllerFlags(0)
        self.command_q = np.zeros(len(JOINTS))
        """The set-points last sent."""
        self.command_qd = np.zeros(len(JOINTS))
        self.reference = np.zeros(2)
        """Where the paddle is being taken now (table frame, m)."""
        self.reference_velocity = np.zeros(2)
        self._ik_q = self.kinematics.rest.copy()
        self._sampler: _Sampler | None = None
        self._command_time_s = -math.inf
        self._head_target: np.ndarray | None = None
        self._home_path: list[np.ndarray] = []
        """The arm postures homing still joins by straight lines, the first the start of the current one."""
        self._home_s = self._home_rate = 0.0
        """Where along the current homing line the set-points are (0 its start, 1 its end) and how fast they move."""
        self._home_stopping = False
        self.stopped_for_timeout = False
        self.link_up = False
        self._enabled_at_us: int | None = None
        """The controller time of the first state answered with enable set since the last hold."""
        # Counters for diagnostics and tests.
        self.rejected_commands = 0
        self.clamped_targets = 0
        self.ik_failures = 0
        self.timeouts = 0
        self.resyncs = 0
        self.shaping_limited = 0
        """Ticks on which no scaling of the arm's step kept its limits and the paddle was moved flat, off its path."""
        self.last_rejection = ''

    # -- requests ---------------------------------------------------------------------------------------
    def enable(self) -> str | None:
        """Leave hold and follow commands (homing first if the paddle is not flat on the table); returns why not, or None.

        From a posture where the paddle is not flat in the workspace (the arm hanging, lifted, folded)
        tracking cannot start: the arm first moves in joint space along a straight line to the rest
        posture, every joint within its velocity and acceleration limits and all of them arriving
        together, then follows commands. Refused, with the reason, when that line would take the
        paddle through the table.
        """
        if not self.link_up:
            return 'cannot enable: the joint controller is not answering'
        if self.flags & _FAULT:
            return 'cannot enable: the joint controller reports a fault'
        if self.mode in (Mode.AGENT, Mode.HOMING):
            return None
        self._start_from(self.q)
        if self._in_play(self.q[self._arm]):
            self.mode = Mode.AGENT
            return None
        path = self._homing_path()
        if isinstance(path, str):
            return f'cannot enable: {path}'
        self._home_path = path
        self._home_s = self._home_rate = 0.0
        self._home_stopping = False
        self.mode = Mode.HOMING
        return None

    def _in_play(self, arm_q: np.ndarray) -> bool:
        """Whether tracking can start from these arm joints: inside their 95 % ranges, the paddle flat in the workspace."""
        rotation, position = self.kinematics.paddle_pose(arm_q)
        arm = self._arm
        return bool(np.all(arm_q >= self.limits.lower[arm]) and np.all(arm_q <= self.limits.upper[arm])
                    and abs(position[2] - self.kinematics.params.height_m) <= _IN_PLAY_HEIGHT_M
                    and rotation[2, 2] >= math.cos(_IN_PLAY_TILT_RAD)
                    and not self.workspace.clamp(float(position[0]), float(position[1]))[2])

    def _homing_path(self) -> list[np.ndarray] | str:
        """Arm postures from where the arm is to the rest posture, joined by straight joint-space lines that keep the
        paddle out of the table: direct, or by way of the rest posture lifted; or why there is none."""
        p, arm = self.params, self._arm
        every = self.humanoid.limits(JOINTS)
        if np.any(self.q < every.lower) or np.any(self.q > every.upper):
            return 'a joint is outside its range in the model; check the joint controller\'s calibration'
        start, rest, lifted = self.q[arm].copy(), self.kinematics.rest, self.kinematics.lifted
        half_length, half_width = p.table_length_m / 2 + p.paddle_radius_m, p.table_width_m / 2 + p.paddle_radius_m

        def into_table(a: np.ndarray, b: np.ndarray) -> np.ndarray | None:
            for s in np.linspace(0.0, 1.0, _HOMING_CHECKS):
                _, position = self.kinematics.paddle_pose(a + s * (b - a))
                if abs(position[0]) <= half_length and abs(position[1]) <= half_width \
                        and position[2] < self.kinematics.params.height_m - _IN_PLAY_HEIGHT_M:
                    return position
            return None

        if into_table(start, rest) is None:
            return [start, rest]
        position = into_table(start, lifted)
        if position is None and into_table(lifted, rest) is None:
            return [start, lifted, rest]
        position = position if position is not None else into_table(start, rest)
        return (f'the paddle is not flat on the table, and every way to the rest posture would take it '
                f'{-position[2] * 1000:.0f} mm into the table at ({position[0]:.2f}, {position[1]:.2f}) m; '
                'lift the arm above the table (or off its end) and enable again')

    def stop(self) -> None:
        """Bring the paddle to a stop within the limits, then hold."""
        if self.mode is Mode.AGENT:
            self.mode = Mode.STOPPING
            self._sampler = None
        elif self.mode is Mode.HOMING:
            self._home_stopping = True

    def link_lost(self) -> None:
        """The controller stopped answering: its watchdog holds the arm; so does the driver from now on."""
        self.link_up = False
        self.mode = Mode.HOLD
        self._sampler = None
        self._last_time_us = None

    def _reject(self, reason: str) -> str:
        self.rejected_commands += 1
        self.last_rejection = reason
        return reason

    def command(self, trajectory: PaddleTrajectory) -> str | None:
        """A paddle command (replaces the previous one); returns why it was rejected, or None."""
        p = self.params
        times, positions, velocities = trajectory.times, trajectory.positions, trajectory.velocities
        n = len(times)
        if n == 0:
            return self._reject('the command has no points')
        if n > p.max_points:
            return self._reject(f'the command has {n} points, more than {p.max_points}')
        if times.shape != (n,) or positions.shape != (n, 2) or velocities.shape != (n, 2):
            return self._reject('every point needs one time, one position and one velocity')
        # Plain floats: a command has a few points, on which numpy's cost per call is most of the work.
        stamps, points, speeds = times.tolist(), positions.tolist(), velocities.tolist()
        coordinates = [v for point in points for v in point]
        rates = [v for speed in speeds for v in speed]
        if not all(map(math.isfinite, [*stamps, *coordinates, *rates])):
            return self._reject('the command has a non-finite value')
        if stamps[0] < 0 or any(b <= a for a, b in itertools.pairwise(stamps)) or stamps[-1] > p.max_horizon_s:
            return self._reject(f'point times must increase from 0 to at most {p.max_horizon_s} s')
        if max(map(abs, coordinates)) > _LARGEST_POSITION_M or max(map(abs, rates)) > _LARGEST_SPEED:
            return self._reject('the command has positions or speeds far beyond the table')
        for i, (x, y) in enumerate(points):
            cx, cy, moved = self.workspace.clamp(x, y)
            if moved:
                self.clamped_targets += 1
                points[i], speeds[i] = [cx, cy], [0.0, 0.0]
        if self.mode is Mode.AGENT:
            self._sampler = _Sampler(stamps, points, speeds, self.time_s, self.reference.tolist(),
                                     self.reference_velocity.tolist())
            self._command_time_s = self.time_s
            self.stopped_for_timeout = False
        return None

    def command_head(self, pan: float, tilt: float) -> str | None:
        """A head set-point (rad), kept inside the head's limits; returns why it was rejected, or None."""
        if not (math.isfinite(pan) and math.isfinite(tilt)):
            return self._reject(f'head command ({pan}, {tilt}) is not finite')
        self._head_target = np.clip([pan, tilt], self._head_lower, self._head_upper)
        return None

    def gaze_angles(self, x: float, y: float, pan_gain: float = 1.0) -> tuple[float, float]:
        """Head pan and tilt that point the camera at (x, y) on the table: bearing and depression from the pan axis.

        Pan turns about z (positive to the robot's left), tilt about y (positive looks down), both zero
        looking along +x; the caller's limits keep the markers in view.
        """
        dx, dy = x - self._head_origin[0], y - self._head_origin[1]
        return pan_gain * math.atan2(dy, dx), math.atan2(self._head_origin[2], math.hypot(dx, dy))

    # -- what the node reads --------------------------------------------------------------------------
    def paddle_state(self) -> PaddleState:
        """The paddle's pose and velocity from the measured joints."""
        return self.kinematics.paddle_state(self.q[self._arm], self.qd[self._arm])

    # -- the loop --------------------------------------------------------------------------------------
    def on_state(self, state: ControllerState) -> bytes:
        """Process one STATE frame; the SETPOINTS frame to send back."""
        dt = 0.0
        if self._last_time_us is not None:
            dt = ((state.time_us - self._last_time_us) & 0xFFFFFFFF) / 1e6
        self._last_time_us = state.time_us
        self.time_s += dt
        self.q[:] = state.position
        self.qd[:] = state.velocity
        self.flags = state.flags
        if not self.link_up:
            self.link_up = True
            self.mode = Mode.HOLD
        flags = int(state.flags)
        if flags & _FAULT:
            self.mode = Mode.HOLD
        if self.mode is not Mode.HOLD and flags & _HOLDING and self._enabled_at_us is not None \
                and (state.answered - self._enabled_at_us) & 0xFFFFFFFF < 0x80000000:
            # The controller held the arm after it had our enabled set-points (its watchdog, a refused
            # frame): go on from where the arm is, with the command as it was.
            self.resyncs += 1
            self._start_from(self.q, keep_command=True)
            self._enabled_at_us = None
            if self.mode is Mode.HOMING:  # its line starts where the arm was: enable again to plan a new one
                self.mode = Mode.HOLD
        if self.mode is Mode.HOLD or dt <= 0 or not np.all(np.isfinite(self.q)):
            self._start_from(self.q)
            self._enabled_at_us = None
            enable = False
        else:
            if self.mode is Mode.HOMING:
                self._home(dt)
            else:
                self._advance(dt)
            enable = True
            if self._enabled_at_us is None:
                self._enabled_at_us = state.time_us
            if self.mode is Mode.STOPPING and np.max(np.abs(self.command_qd)) < _AT_REST and \
                    np.max(np.abs(self.reference_velocity)) < _AT_REST:
                self.mode = Mode.HOLD
        reply = JointSetpoints(state.time_us, enable, tuple(self.command_q.tolist()),
                               tuple(self.command_qd.tolist()))
        data = encode_setpoints(reply, self._seq)
        self._seq = (self._seq + 1) & 0xFFFF
        return data

    def _home(self, dt: float) -> None:
        """One tick along the homing path's current line: its parameter s within the slowest joint's limits."""
        arm, path = self._arm, self._home_path
        span = path[1] - path[0]
        longest = np.maximum(np.abs(span), 1e-9)
        target = self._home_s if self._home_stopping else 1.0
        s, rate = track(self._home_s, self._home_rate, target, 0.0, dt, max_velocity=float(np.min(self._velocity[arm] / longest)),
                        max_acceleration=float(np.min(self._acceleration[arm] / longest)))
        self._home_s, self._home_rate = min(s, 1.0), rate
        self.command_q[arm] = path[0] + self._home_s * span
        self.command_qd[arm] = self._home_rate * span
        self.command_qd[self._head] = 0.0
        if abs(self._home_rate) * np.max(longest) >= _AT_REST or not (self._home_stopping or self._home_s >= 1.0):
            return
        self.command_qd[arm] = 0.0
        if self._home_stopping:
            self.mode = Mode.HOLD
        elif len(path) > 2:  # at rest at a way point: on to the next line
            self._home_path, self._home_s = path[1:], 0.0
        else:
            self._start_from(self.command_q)
            self.mode = Mode.AGENT

    def _start_from(self, q: np.ndarray, *, keep_command: bool = False) -> None:
        """Set-points, reference and IK seed at joints ``q``, at rest, so nothing jumps when control resumes."""
        self.command_q = np.clip(q, self.limits.lower, self.limits.upper)
        self.command_qd = np.zeros(len(JOINTS))
        arm = self.command_q[self._arm]
        _, position = self.kinematics.paddle_pose(arm)
        x, y, _ = self.workspace.clamp(float(position[0]), float(position[1]))
        self.reference = np.array([x, y])
        self.reference_velocity = np.zeros(2)
        self._ik_q = arm.copy()
        if not keep_command:
            self._sampler = None
            self._head_target = None

    def _advance(self, dt: float) -> None:
        x, y, posture_gain = self._next_reference(dt)
        # Tracking: the posture drifts to the middle of the ranges slowly, so the joints' motion is the paddle's.
        solution = self.kinematics.solve(x, y, self._ik_q, restarts=0, posture_gain=posture_gain,
                                         refine=True)
        if not solution.reached:
            solution = self.kinematics.solve(x, y, self.workspace.reachability.seed(x, y))
        arm = self._arm
        goal = solution.q if solution.reached else self._ik_q  # never a posture off the table
        if not solution.reached:
            self.ik_failures += 1
        q, qd = self.command_q[arm], self.command_qd[arm]
        fraction = self._feasible_fraction(goal - q, qd, dt)
        if fraction is not None and fraction > 1.0:
            ahead = self.reference + fraction * (np.array([x, y]) - self.reference)
            if self.workspace.clamp(float(ahead[0]), float(ahead[1]))[2]:
                fraction = None
        if fraction is not None:
            # The whole step scaled along itself: the paddle stays on its path, only later than asked.
            new_q = q + fraction * (goal - q)
            self.command_qd[arm] = (new_q - q) / dt
            self.command_q[arm] = new_q
            step = np.array([x, y]) - self.reference
            self.reference = self.reference + fraction * step
            self.reference_velocity = fraction * step / dt
            self._ik_q = new_q if fraction < 1.0 else goal
        else:
            # No scaling of this step keeps every joint's limits (the path turns more sharply than the joints can):
            # brake the paddle on the table, flat, as hard as the joints allow; once they are slow enough, the
            # inverse kinematics' steps scale again and the paddle goes on to its target.
            self.shaping_limited += 1
            low, high = self._rate_bounds(qd, dt)
            new_q = q + self._flat_brake(q, low, high, dt) * dt
            self.command_q[arm], self.command_qd[arm] = new_q, (new_q - q) / dt
            _, position = self.kinematics.paddle_pose(new_q)
            self.reference_velocity = (position[:2] - self.reference) / dt
            self.reference = position[:2].copy()
            self._ik_q = new_q
        head = self._head
        head_target = self._head_target if self._head_target is not None else self.command_q[head]
        self.command_q[head], self.command_qd[head] = zip(*(
            track(q, qd, target, 0.0, dt, max_velocity=most_v, max_acceleration=most_a, lower=low, upper=high)
            for q, qd, target, most_v, most_a, low, high in zip(
                self.command_q[head].tolist(), self.command_qd[head].tolist(), head_target.tolist(),
                self._velocity[head].tolist(), self._acceleration[head].tolist(), self._head_lower.tolist(),
                self._head_upper.tolist(), strict=True)), strict=True)


    def _next_reference(self, dt: float) -> tuple[float, float, float]:
        """The paddle's reference one tick on (x, y, inside the workspace) and the posture gain to track it with:
        the command's target within the paddle's speed and acceleration, braking for the edges and its stop."""
        return self._shape(dt, *self._target())

    def _target(self) -> tuple[float, float, float, float, list[float] | None, float]:
        """Where the reference heads now, inside the workspace (x, y, vx, vy), where the command stops once on its last
        segment (None before), and the posture gain: a command's target, or the reference at rest without one."""
        p = self.params
        sampler = self._sampler
        if self.mode is Mode.AGENT and sampler is not None and self.time_s - self._command_time_s <= p.command_timeout_s:
            target_x, target_y, target_vx, target_vy = sampler.sample(self.time_s)
            x, y, _ = self.workspace.clamp(target_x, target_y)
            return x, y, target_vx, target_vy, sampler.stop_point(self.time_s), p.tracking_posture_gain
        if self.mode is Mode.AGENT and sampler is not None:
            self.timeouts += 1
            self.stopped_for_timeout = True
            self._sampler = None
        # Stop: the target is where the reference is, at rest; the tracker decelerates onto it. A stopped arm stands
        # still, spare joints included.
        x, y = self.reference.tolist()
        return x, y, 0.0, 0.0, None, 0.0

    def _shape(self, dt: float, x: float, y: float, target_vx: float, target_vy: float, stop_at: list[float] | None,
               posture_gain: float) -> tuple[float, float, float]:
        """:meth:`_next_reference` towards a target (:meth:`_target`)."""
        p = self.params
        reference_x, reference_y = self.reference.tolist()
        acceleration = self._reachable_acceleration()
        most = min(p.max_paddle_acceleration, acceleration)
        braking = min(p.edge_braking, acceleration)
        x_min, x_max, y_min, y_max = self._edges
        velocity_x, velocity_y = self.reference_velocity.tolist()
        candidate_x, _ = track(reference_x, velocity_x, x, target_vx, dt, max_velocity=p.max_paddle_speed,
                               max_acceleration=most, lower=x_min, upper=x_max, braking=braking)
        candidate_y, _ = track(reference_y, velocity_y, y, target_vy, dt, max_velocity=p.max_paddle_speed,
                               max_acceleration=most, lower=y_min, upper=y_max, braking=braking)
        if stop_at is not None:
            # On the command's last segment: no faster towards where it stops than the arm can still stop there,
            # or a target that brakes harder than the arm (a command re-planned every few periods) is overshot.
            end_x, end_y, _ = self.workspace.clamp(*stop_at)
            candidate_x = _short_of(reference_x, candidate_x, end_x, most, dt)
            candidate_y = _short_of(reference_y, candidate_y, end_y, most, dt)
        x, y, _ = self.workspace.clamp(candidate_x, candidate_y)
        return x, y, posture_gain

    def _reachable_acceleration(self) -> float:
        """The paddle acceleration the arm has where it is now (:meth:`_paddle_acceleration` at the IK's joints)."""
        return self._paddle_acceleration(self._ik_q)

    def _feasible_fraction(self, step: np.ndarray, velocity: np.ndarray, dt: float) -> float | None:
        """The s nearest 1 in [0, _MOST_AHEAD] for which moving ``s * step`` this tick keeps every arm joint's limits.

        The joint velocity s step / dt must stay within the velocity limit, within one tick's
        acceleration of the previous velocity, and below what can still brake before the position
        limits. s < 1: the joints cannot go as fast as the paddle's reference asks, so it is slowed;
        s > 1: they cannot slow down as fast, so the reference is carried on along the same step. None
        when no s does (the path turns more sharply than the joints can).
        """
        rate = step / dt
        low, high = self._rate_bounds(velocity, dt)
        # low <= s rate <= high for every joint: an interval of s.
        s_low, s_high = 0.0, _MOST_AHEAD
        for r, lo, hi in zip(rate.tolist(), low.tolist(), high.tolist(), strict=True):
            if abs(r) < 1e-12:
                if lo > 0.0 or hi < 0.0:
                    return None
                continue
            a, b = (lo / r, hi / r) if r > 0 else (hi / r, lo / r)
            s_low, s_high = max(s_low, a), min(s_high, b)
        if s_low > s_high:
            return None
        return min(max(1.0, s_low), s_high)

    def _paddle_acceleration(self, arm_q: np.ndarray) -> float:
        """The paddle acceleration (m/s^2 along each table axis) the arm has at these joints in any direction.

        The joint rates per unit of paddle velocity on the table, with the paddle held flat, are the
        first two columns of the flat task's pseudo-inverse; each joint's row of them bounds what its
        acceleration limit allows the paddle (a share of it: the path's curvature and the joints'
        centripetal terms need the rest). Near the stretched or folded edges of the reach these rows
        grow, and the reference turns and brakes more gently before the joints would have to. (Speed
        needs no such bound: a step too fast for the joints is slowed along the path.)
        """
        jacobian, _ = self.kinematics.flat_task(arm_q)
        # J^T (J J^T)^-1 for the table's two axes (a 5 x 5 solve, not an SVD; a hair of damping near singular postures).
        per_paddle = jacobian.T @ np.linalg.solve(jacobian @ jacobian.T + _PINV_DAMPING, _PLANAR)
        gain = np.maximum(np.sum(np.abs(per_paddle), axis=1), 1e-9)  # a per-axis limit moves both axes at once
        return _CAPACITY * float(np.min(self._acceleration[self._arm] / gain))

    def _rate_bounds(self, velocity: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray]:
        """The arm joints' rates allowed this tick: within the velocity limits, one tick's acceleration of
        ``velocity``, and what can still brake before the position limits (one tick late included)."""
        arm = self._arm
        most = self._acceleration[arm]
        q = self.command_q[arm]
        brake_up = most * (np.sqrt(dt * dt + 2.0 * np.maximum(self.limits.upper[arm] - q, 0.0) / most) - dt)
        brake_down = most * (np.sqrt(dt * dt + 2.0 * np.maximum(q - self.limits.lower[arm], 0.0) / most) - dt)
        high = np.minimum(np.minimum(self._velocity[arm], brake_up), velocity + most * dt)
        low = np.maximum(np.maximum(-self._velocity[arm], -brake_down), velocity - most * dt)
        # Braking before a limit never needs more than the acceleration allows, so the box is empty only by rounding.
        return np.minimum(low, high), np.maximum(low, high)

    def _flat_brake(self, q: np.ndarray, low: np.ndarray, high: np.ndarray, dt: float) -> np.ndarray:
        """Joint rates in [low, high] that hold the paddle flat on its plane first, then stop it on the table.

        A bounded least squares on the flat task's Jacobian: the height and tilt rows weigh far more than
        the planar ones, so where the limits allow no rate that does both the paddle slides on rather than
        leave the plane; a faint pull of every joint towards rest settles the spare ones.
        """
        jacobian, error = self.kinematics.flat_task(q)
        wanted = np.concatenate((np.zeros(2), error[2:] * (_FLAT_GAIN / dt)))
        weights = np.array([1.0, 1.0, _FLAT_WEIGHT, _FLAT_WEIGHT * _TILT_LEVER_M, _FLAT_WEIGHT * _TILT_LEVER_M])
        rows = np.vstack((jacobian * weights[:, None], _SETTLE * np.eye(len(q))))
        values = np.concatenate((wanted * weights, np.zeros(len(q))))
        return lsq_linear(rows, values, bounds=(low, high), method='bvls').x

