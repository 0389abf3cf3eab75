"""The maze driver's logic: levelling, modes, the position loop and every safety rule of the board.

This is the code that drives the real motor board; ``maze_driver`` only moves bytes and messages.
It answers every STATUS frame with one COMMAND, and keeps these promises whatever it is sent:

- The board tilt never leaves ``[-max_tilt, max_tilt]`` and never turns faster than ``max_rate``:
  the reference is rate- and range-limited, the rate demand is clipped and braked so the board
  can stop before a limit, and the motors (rate control by voltage) never overshoot a rate demand.
- NaN, infinite and out-of-range tilt commands are rejected and counted; the last valid one stays.
- In agent mode, no valid command for ``command_timeout`` holds the board where it is.
- Nothing moves before the board is levelled: levelling drives the board until the level sensor
  reads zero, then zeroes the encoders there. A board that lost its zero (power cycle) is
  unlevelled again.
- A lost link disables the motors (the board's own watchdog stops them too) and drops to hold;
  when frames come back the driver resumes in hold, so nothing moves until asked again.

Time is the board's clock from its STATUS frames, so the loop behaves identically in real time and
in a simulation that runs faster or slower than real time.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass

from lfo_primitives_ros.maze.board_protocol import (
    BoardCommand,
    BoardStatus,
    StatusFlags,
    encode_command,
    encode_zero,
)

__all__ = ['DriverParams', 'DriverState', 'MazeDriverCore', 'Mode']

_ZEROED = int(StatusFlags.ZEROED)
_FAULT = int(StatusFlags.FAULT)


class Mode(enum.Enum):
    HOLD = 'hold'
    TELEOP = 'teleop'
    AGENT = 'agent'


class DriverState(enum.Enum):
    UNLEVELLED = 'unlevelled'
    LEVELLING = 'levelling'
    ZEROING = 'zeroing'
    READY = 'ready'
    LINK_LOST = 'link_lost'


@dataclass(frozen=True, kw_only=True)
class DriverParams:
    max_tilt: float = 0.06
    """Hard tilt limit (rad): the board never goes past it; commands beyond it are rejected."""
    limit_margin: float = 0.002
    """The reference stays this far inside the hard limit, so tracking error cannot cross it."""
    max_rate: float = 0.5
    position_gain: float = 12.0
    """Rate demand per radian of position error (1/s); 12 keeps the loop near critically damped."""
    motor_max_rate: float = 1.0
    """The motors' rate at full effort (rad/s), from the board's data sheet."""
    motor_deadband: float = 0.02
    """Smallest effort that moves a motor (static friction); smaller demands are raised to it."""
    rate_deadzone: float = 2e-3
    """Rate demands below this (rad/s) are left at zero, so a held board does not hunt."""
    motor_time_constant_s: float = 0.04
    """How slowly (s) a motor's rate follows its drive; set at or above the real one, as it sizes
    the braking distance the driver keeps from the limits."""
    barrier_margin: float = 0.0015
    """The coasting stop point is kept this far (rad) inside the hard limit: it covers the lag and
    quantisation of the measured rate and the levelling residual between encoders and true tilt."""
    command_hold_s: float = 0.05
    """The longest the board may act on one command: until the next one, or until its own watchdog
    stops the motors (50 ms). A late answer (a busy host, a slow link) leaves the last effort on
    that long, so the barrier must hold for it too, not only for one board period."""
    knob_ratio: float = 0.1
    """Board tilt per knob angle in teleop mode."""
    command_timeout_s: float = 0.1
    motor_counts_per_rad: float = 400_000 / (2 * math.pi)
    knob_counts_per_rad: float = 4096 / (2 * math.pi)
    level_tolerance: float = 3e-4
    level_settle_s: float = 0.5
    level_timeout_s: float = 20.0

    def __post_init__(self) -> None:
        for name, value in vars(self).items():
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f'{name} must be a positive finite number, got {value}')


def _clamp(value: float, limit: float) -> float:
    """``max(-limit, min(limit, value))``, NaN included, without two builtin calls (12 clamps a period)."""
    upper = value if value < limit else limit
    return upper if upper > -limit else -limit


class _Axis:
    """Reference and rate demand for one tilt axis."""

    def __init__(self, params: DriverParams) -> None:
        self._p = params
        self._least_demand = params.motor_deadband * params.motor_max_rate
        self.angle = 0.0
        self.rate = 0.0
        self.raw_rate = 0.0
        self.reference = 0.0

    def measure(self, angle: float, dt: float) -> None:
        if dt > 0:
            raw_rate = self.raw_rate = (angle - self.angle) / dt
            # One encoder count per frame is 4 mrad/s: smooth over 20 ms for reporting.
            blend = dt / 0.02
            self.rate += (raw_rate - self.rate) * (blend if blend < 1.0 else 1.0)
        self.angle = angle

    def effort(self, setpoint: float, dt: float, reach: float, limit: float) -> float:
        """Move the reference towards ``setpoint`` within ``reach``; the effort that tracks it.

        ``limit`` is the hard limit the board must never pass. The motor's rate follows its drive
        with time constant tau, so a board turning at w coasts w * tau further once the drive is
        cut. The rate demand is bounded so that after this step that coasting stop point stays
        inside the limit (less a margin): a barrier that holds for every set-point sequence.
        """
        p = self._p
        max_rate = p.max_rate
        target = _clamp(setpoint, reach)
        previous = self.reference
        reference = self.reference = _clamp(previous + _clamp(target - previous, max_rate * dt), reach)
        reference_rate = (reference - previous) / dt if dt > 0 else 0.0
        angle = self.angle
        demand = _clamp(reference_rate + p.position_gain * (reference - angle), max_rate)
        if abs(demand) < p.rate_deadzone:
            demand = 0.0
        else:
            least = self._least_demand
            demand = math.copysign(least if least > abs(demand) else abs(demand), demand)
        tau, w = p.motor_time_constant_s, self.raw_rate
        bound = limit - p.barrier_margin
        highest = w + ((bound - angle) / (dt + tau) - w) * tau / dt
        lowest = w + ((-bound - angle) / (dt + tau) - w) * tau / dt
        # Held for h (the answer is late) the drive u stops the board at angle + u h + w (tau - dt) at
        # most (the motor's first-order lag, summed over the held periods and the coast after them).
        hold = p.command_hold_s if p.command_hold_s > dt else dt
        coast = w * (tau - dt)
        held_highest = (bound - angle - coast) / hold
        held_lowest = (-bound - angle - coast) / hold
        highest = held_highest if held_highest < highest else highest
        lowest = held_lowest if held_lowest > lowest else lowest
        # min(max(demand, lowest), highest) and the clamp below, spelled out as the builtins decide
        demand = lowest if lowest > demand else demand
        demand = _clamp(highest if highest < demand else demand, max_rate)
        return demand / p.motor_max_rate


class MazeDriverCore:
    """Feed it every STATUS frame and every command; send what it returns to the board."""

    def __init__(self, params: DriverParams) -> None:
        self.params = params
        self.state = DriverState.UNLEVELLED
        self.mode = Mode.HOLD
        self._axes = (_Axis(params), _Axis(params))
        self.knobs = (0.0, 0.0)
        self.level = (0.0, 0.0)
        self._offset = [0.0, 0.0]
        self._command: tuple[float, float] | None = None
        self._command_time_s = -math.inf
        self._hold = (0.0, 0.0)
        self.holding_for_timeout = False
        self.time_s = 0.0
        self._last_time_us: int | None = None
        self._level_started_s = 0.0
        self._level_good_since_s: float | None = None
        self.rejected_commands = 0
        self.watchdog_holds = 0
        self.last_status: BoardStatus | None = None
        self.fault = ''

    # -- what the node reads -------------------------------------------------------------------
    @property
    def tilt(self) -> tuple[float, float]:
        """Board tilt from the encoders (rad); meaningful once levelled."""
        return (self._axes[0].angle, self._axes[1].angle)

    @property
    def tilt_rate(self) -> tuple[float, float]:
        return (self._axes[0].rate, self._axes[1].rate)

    @property
    def levelled(self) -> bool:
        return self.state is DriverState.READY

    # -- requests --------------------------------------------------------------------------------
    def set_mode(self, mode: Mode) -> str | None:
        """Switch mode; returns why not, or None. Only hold is allowed before levelling."""
        if mode is not Mode.HOLD and not self.levelled:
            return f'cannot enter {mode.value} mode: the board is {self.state.value}; level it first'
        if mode is not self.mode:
            self.mode = mode
            self._hold = (self._axes[0].reference, self._axes[1].reference)
            self._command = None
            self.holding_for_timeout = False
        return None

    def command_tilt(self, x: float, y: float) -> str | None:
        """A tilt set-point (rad) for agent mode; returns why it was rejected, or None."""
        limit = self.params.max_tilt
        if not (math.isfinite(x) and math.isfinite(y)):
            self.rejected_commands += 1
            return f'tilt command ({x}, {y}) is not finite'
        if abs(x) > limit or abs(y) > limit:
            self.rejected_commands += 1
            return f'tilt command ({x:.4f}, {y:.4f}) rad exceeds the limit of {limit} rad'
        self._command = (x, y)
        self._command_time_s = self.time_s
        self.holding_for_timeout = False
        return None

    def start_levelling(self) -> str | None:
        if self.state is DriverState.LINK_LOST:
            return 'cannot level: the link to the motor board is down'
        if self.state in (DriverState.LEVELLING, DriverState.ZEROING):
            return 'levelling is already running'
        self.state = DriverState.LEVELLING
        self.mode = Mode.HOLD
        self._level_started_s = self.time_s
        self._level_good_since_s = None
        self._offset = [level - axis.angle for level, axis in zip(self.level, self._axes, strict=True)]
        self._reference_at_angle()
        self.fault = ''
        return None

    def link_lost(self) -> None:
        """The board stopped answering: no command can reach it, so stop trusting anything."""
        self.state = DriverState.LINK_LOST
        self.mode = Mode.HOLD
        self._command = None
        self._last_time_us = None

    # -- the loop ---------------------------------------------------------------------------------
    def on_status(self, status: BoardStatus) -> bytes:
        """Process one STATUS frame; the bytes to send back (always one COMMAND, maybe a ZERO)."""
        p = self.params
        axis_x, axis_y = self._axes
        seq, time_us, flags, motor_x, motor_y, knob_x, knob_y, level_x, level_y = status
        dt = 0.0
        if self._last_time_us is not None:
            dt = ((time_us - self._last_time_us) & 0xFFFFFFFF) / 1e6
        self._last_time_us = time_us
        self.time_s += dt
        self.last_status = status
        flags = int(flags)  # IntFlag's own & runs in Python
        zeroed = bool(flags & _ZEROED)
        axis_x.measure(motor_x / p.motor_counts_per_rad, dt)
        axis_y.measure(motor_y / p.motor_counts_per_rad, dt)
        self.knobs = (knob_x / p.knob_counts_per_rad, knob_y / p.knob_counts_per_rad)
        self.level = (level_x, level_y)

        if self.state is DriverState.LINK_LOST:
            self.state = DriverState.READY if zeroed else DriverState.UNLEVELLED
            self.mode = Mode.HOLD
            self._hold = self.tilt
            self._reference_at_angle()
        if self.state is DriverState.READY and not zeroed:
            self.state = DriverState.UNLEVELLED
            self.mode = Mode.HOLD
            self.fault = 'the board lost its encoder zero (power cycle?); level it again'
        if flags & _FAULT:
            self.fault = 'the board reports a motor fault'

        extra = b''
        if self.state is DriverState.READY:
            setpoints = self._setpoints()
        elif self.state is DriverState.LEVELLING:
            setpoints, extra = self._levelling(dt)
        elif self.state is DriverState.ZEROING:
            setpoints = None
            if zeroed:
                self.state = DriverState.READY
                self._reference_at_angle()
                self._hold = self.tilt
                setpoints = self._hold
        else:
            setpoints = None

        if setpoints is None or dt <= 0:
            if setpoints is None:
                self._reference_at_angle()
            command = BoardCommand(seq, setpoints is not None, 0.0, 0.0)
        else:
            limit = p.max_tilt if self.state is DriverState.READY else p.max_tilt / 2
            reach = limit - p.limit_margin
            command = BoardCommand(seq, True, axis_x.effort(setpoints[0], dt, reach, limit),
                                   axis_y.effort(setpoints[1], dt, reach, limit))
        return encode_command(command) + extra

    def _reference_at_angle(self) -> None:
        """Put both references where the board is, so nothing jumps when control resumes."""
        for axis in self._axes:
            axis.reference = axis.angle

    def _setpoints(self) -> tuple[float, float]:
        p = self.params
        if self.mode is Mode.TELEOP:
            return (self.knobs[0] * p.knob_ratio, self.knobs[1] * p.knob_ratio)
        if self.mode is Mode.AGENT:
            if self._command is not None and self.time_s - self._command_time_s <= p.command_timeout_s:
                return self._command
            if not self.holding_for_timeout:
                self.holding_for_timeout = True
                self.watchdog_holds += 1
                self._hold = (self._axes[0].reference, self._axes[1].reference)
                self._command = None
        return self._hold

    def _levelling(self, dt: float) -> tuple[tuple[float, float] | None, bytes]:
        """Drive the board to where the level sensor reads zero, then zero the encoders there.

        The sensor reads the true tilt; the encoders read it minus an unknown constant offset.
        Averaging (sensor - encoder) estimates that offset without lag from the board's motion,
        so the set-point (-offset) is steady and the loop cannot oscillate on sensor lag.
        """
        p = self.params
        blend = min(1.0, dt / 0.2)
        for i, axis in enumerate(self._axes):
            self._offset[i] += (self.level[i] - axis.angle - self._offset[i]) * blend
        if self.time_s - self._level_started_s > p.level_timeout_s:
            self.state = DriverState.UNLEVELLED
            self.fault = f'levelling did not converge within {p.level_timeout_s:g} s'
            return None, b''
        error = max(abs(offset + axis.angle) for offset, axis in zip(self._offset, self._axes, strict=True))
        if error < p.level_tolerance and self.time_s - self._level_started_s > p.level_settle_s:
            if self._level_good_since_s is None:
                self._level_good_since_s = self.time_s
            if self.time_s - self._level_good_since_s >= p.level_settle_s:
                self.state = DriverState.ZEROING
                return self.tilt, encode_zero()
        else:
            self._level_good_since_s = None
        return (-self._offset[0], -self._offset[1]), b''
