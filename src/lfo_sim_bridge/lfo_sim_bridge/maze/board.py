"""The maze cell's motor board as the simulator emulates it: motors, encoders, knobs, level sensor.

It speaks the real board's protocol (:mod:`lfo_primitives_ros.maze.board_protocol`), so the driver
that will run the real cell runs here unchanged. What the driver cannot see is modelled too: at
power-up the board rests off level by a few milliradians and the encoders count from there, so the
driver must level it with the level sensor before the encoder angles mean anything.

Each tilt axis is a geared DC motor under voltage control: its rate approaches ``effort * max_rate``
with the motor's time constant (so the acceleration is torque-limited), efforts inside a small
deadband do not move it (static friction), and mechanical stops end the travel.

Two things a real board has and its model need not (both zero by default, the nominal board): play
in the gears (``backlash_rad``: the encoder on the motor turns that far before the board follows, so
the tilt the driver counts and the board's differ by up to half of it), and a level sensor whose
zero is off by less than its resolution (``level_bias_rad``: levelling to where it reads zero leaves
the board tilted by that much, which the driver cannot know).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from lfo_primitives_ros.maze.board_protocol import BoardCommand, BoardStatus, BoardZero, StatusFlags, status_flags

__all__ = ['BoardParams', 'SimulatedMotorBoard', 'TiltMotor']

_MOTORS_ENABLED = int(StatusFlags.MOTORS_ENABLED)
_WATCHDOG = int(StatusFlags.WATCHDOG)
_ZEROED = int(StatusFlags.ZEROED)


@dataclass(frozen=True, kw_only=True)
class BoardParams:
    max_rate: float = 1.0
    """Motor rate at full effort (rad/s of board tilt)."""
    time_constant_s: float = 0.03
    deadband: float = 0.02
    stop_rad: float = 0.12
    """Mechanical end stops of the tilt travel (rad either way)."""
    motor_counts_per_rad: float = 400_000 / (2 * math.pi)
    """2000-line quadrature encoder (x4) on the motor, 50:1 gear to the board."""
    knob_counts_per_rad: float = 4096 / (2 * math.pi)
    level_noise_rad: float = 2e-4
    initial_offset_rad: float = 0.01
    """Largest off-level tilt the board may rest at after power-up (drawn per axis)."""
    watchdog_s: float = 0.05
    """The board stops the motors when no COMMAND has arrived for this long."""
    status_rate_hz: float = 240.0
    backlash_rad: float = 0.0
    """Total play between motor and board (rad of board tilt)."""
    level_bias_rad: tuple[float, float] = (0.0, 0.0)
    """What the level sensor reads on a truly level board, per axis."""

    def __post_init__(self) -> None:
        if not (math.isfinite(self.backlash_rad) and 0.0 <= self.backlash_rad < self.stop_rad):
            raise ValueError(f'backlash_rad must be within [0, stop_rad), got {self.backlash_rad}')
        if len(self.level_bias_rad) != 2 or not all(math.isfinite(b) for b in self.level_bias_rad):
            raise ValueError(f'level_bias_rad must be two finite numbers, got {self.level_bias_rad}')
        if not (math.isfinite(self.time_constant_s) and self.time_constant_s > 0.0):
            raise ValueError(f'time_constant_s must be positive, got {self.time_constant_s}')


class TiltMotor:
    """One tilt axis: the motor's angle (rad of board tilt, what its encoder counts), its rate
    (rad/s) and the board's angle about this axis (``tilt``), which lags the motor through the gears' play."""

    def __init__(self, params: BoardParams, angle: float) -> None:
        self._p = params
        self._play = params.backlash_rad / 2
        self.angle = angle
        self.rate = 0.0
        self.tilt = angle

    def step(self, effort: float, dt: float) -> None:
        p = self._p
        if abs(effort) < p.deadband:
            drive = 0.0
        else:  # max(-1, min(1, effort)) without the builtin calls: this runs 480 times a simulated second
            full = effort if effort < 1.0 else 1.0
            drive = (full if full > -1.0 else -1.0) * p.max_rate
        blend = dt / p.time_constant_s
        self.rate += (drive - self.rate) * (blend if blend < 1.0 else 1.0)
        self.angle += self.rate * dt
        if abs(self.angle) > p.stop_rad:
            self.angle = math.copysign(p.stop_rad, self.angle)
            self.rate = 0.0
        # The board stays where it is (its gimbal's friction) until the motor takes up the play.
        play = self._play
        if self.angle - self.tilt > play:
            self.tilt = self.angle - play
        elif self.tilt - self.angle > play:
            self.tilt = self.angle + play


class SimulatedMotorBoard:
    """The board's state and its side of the protocol, advanced by the simulator's clock."""

    def __init__(self, params: BoardParams, rng: np.random.Generator) -> None:
        self.params = params
        self._rng = rng
        offsets = rng.uniform(-params.initial_offset_rad, params.initial_offset_rad, 2)
        self.motors = (TiltMotor(params, float(offsets[0])), TiltMotor(params, float(offsets[1])))
        self._encoder_zero = [float(offsets[0]), float(offsets[1])]
        self.zeroed = False
        self.knobs = [0.0, 0.0]
        self.enabled = False
        self._efforts = (0.0, 0.0)
        self._last_command_s = -math.inf
        self.watchdog_tripped = False
        self._seq = 0
        self.last_sent_seq = -1
        self.last_answered = -1

    @property
    def tilt(self) -> tuple[float, float]:
        """The board's true tilt (rad) about x and y."""
        return (self.motors[0].tilt, self.motors[1].tilt)

    @property
    def tilt_rate(self) -> tuple[float, float]:
        return (self.motors[0].rate, self.motors[1].rate)

    def receive(self, frame: object, now_s: float) -> None:
        """Act on one frame from the host."""
        if isinstance(frame, BoardCommand):
            self.enabled = frame.enable
            self._efforts = (frame.effort_x, frame.effort_y)
            self._last_command_s = now_s
            self.watchdog_tripped = False
            self.last_answered = frame.answers
        elif isinstance(frame, BoardZero):
            self._encoder_zero = [m.angle for m in self.motors]
            self.zeroed = True

    def advance(self, dt: float, now_s: float) -> None:
        """Run the motors for ``dt`` seconds ending at board time ``now_s``."""
        if now_s - self._last_command_s > self.params.watchdog_s:
            self.watchdog_tripped = self.enabled or self.watchdog_tripped
            self._efforts = (0.0, 0.0)
        effort_x, effort_y = self._efforts if self.enabled else (0.0, 0.0)
        motor_x, motor_y = self.motors
        motor_x.step(effort_x, dt)
        motor_y.step(effort_y, dt)

    def status(self, now_s: float) -> BoardStatus:
        """The status frame the board sends now; each call is the next sequence number."""
        p = self.params
        flags = 0
        if self.enabled and not self.watchdog_tripped:
            flags |= _MOTORS_ENABLED
        if self.watchdog_tripped:
            flags |= _WATCHDOG
        if self.zeroed:
            flags |= _ZEROED
        noise_x, noise_y = self._rng.normal(0.0, p.level_noise_rad, 2).tolist()
        bias_x, bias_y = p.level_bias_rad
        seq = self.last_sent_seq = self._seq
        self._seq = (self._seq + 1) & 0xFFFF
        motor_x, motor_y = self.motors
        zero_x, zero_y = self._encoder_zero
        knob_x, knob_y = self.knobs
        return BoardStatus(  # positional: keywords would double what building the frame costs
            seq, int(now_s * 1e6), status_flags(flags),
            round((motor_x.angle - zero_x) * p.motor_counts_per_rad),
            round((motor_y.angle - zero_y) * p.motor_counts_per_rad),
            round(knob_x * p.knob_counts_per_rad), round(knob_y * p.knob_counts_per_rad),
            motor_x.tilt + bias_x + noise_x, motor_y.tilt + bias_y + noise_y,
        )
