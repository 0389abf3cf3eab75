"""The humanoid's joint controller as the simulator emulates it: its side of the UDP protocol and its watchdog.

It speaks the real controller's protocol (:mod:`lfo_primitives_ros.hockey.arm_protocol`) on an
emulated peer, so the driver that will drive the real arm runs here unchanged. It applies the
set-points it is sent to a plant (the cell's physics: the servos track them) and holds every joint
where it is, as the real controller does, when the host clears enable, when SETPOINTS stop for the
watchdog's 20 ms, or when a frame it was sent carries a non-finite value. It does not clamp what it
is sent: a driver that asked for too much would show in the plant's ground truth, which is what the
driver's safety tests measure.
"""

from __future__ import annotations

import math
from typing import Protocol

import numpy as np

from lfo_primitives_ros.devices.framing import FrameDecoder
from lfo_primitives_ros.hockey.arm_protocol import (
    ARM_FORMAT,
    STATE_PERIOD_S,
    WATCHDOG_S,
    ControllerFlags,
    ControllerState,
    JointSetpoints,
    encode_state,
)
from lfo_sim_bridge.device_link import EmulatedPeer

__all__ = ['JointControllerEmulator', 'JointPlant']


class JointPlant(Protocol):
    """What the controller drives: joint servos (HockeyPhysics is one), in the protocol's joint order."""

    def set_joint_targets(self, q: np.ndarray, qd: np.ndarray) -> None:
        ...

    def joint_state(self) -> tuple[np.ndarray, np.ndarray]:
        ...


class JointControllerEmulator:
    """Call :meth:`step` with the simulated time at least every 2 ms; it sends STATE at 500 Hz of that time."""

    def __init__(self, peer: EmulatedPeer, plant: JointPlant, *, period_s: float = STATE_PERIOD_S,
                 watchdog_s: float = WATCHDOG_S) -> None:
        self.peer, self.plant = peer, plant
        self.period_s, self.watchdog_s = period_s, watchdog_s
        self.decoder = FrameDecoder(ARM_FORMAT, datagrams=True)
        self.tracking = False
        """Following the host's set-points (else holding)."""
        self.watchdog_tripped = False
        self.fault = False
        self.refused = 0
        """SETPOINTS frames with a non-finite value, refused."""
        self.setpoints_applied = 0
        self.applied: tuple[np.ndarray, np.ndarray] | None = None
        """The set-points the plant was last given (positions, velocities): the ground truth of what was commanded."""
        self._answered = 0
        self._last_setpoints_s = -math.inf
        self._next_state_s = 0.0
        self._seq = 0
        self._hold_at: np.ndarray | None = None

    def step(self, now_s: float) -> None:
        """Read what the host sent, run the watchdog, drive the plant, and send STATE if one is due."""
        for frame in self._receive():
            if isinstance(frame, JointSetpoints):
                self._apply(frame, now_s)
        if self.tracking and now_s - self._last_setpoints_s > self.watchdog_s:
            self.watchdog_tripped = True
            self._hold()
        if now_s + 1e-9 >= self._next_state_s:
            self._next_state_s = max(self._next_state_s + self.period_s, now_s)
            self._send(now_s)

    def _receive(self) -> list:
        frames = []
        if self.peer.connected:
            data = self.peer.read()
            if data:
                frames = self.decoder.feed(data)
        return frames

    def _apply(self, frame: JointSetpoints, now_s: float) -> None:
        position, velocity = np.array(frame.position), np.array(frame.velocity)
        if not (np.all(np.isfinite(position)) and np.all(np.isfinite(velocity))):
            self.refused += 1
            self._hold()
            return
        self._last_setpoints_s = now_s
        self._answered = frame.answers
        self.watchdog_tripped = False
        if not frame.enable or self.fault:
            self._hold()
            return
        self.tracking = True
        self._hold_at = None
        self.setpoints_applied += 1
        self.applied = (position, velocity)
        self.plant.set_joint_targets(position, velocity)

    def _hold(self) -> None:
        """Servo every joint on where it is now, velocity zero (once: then it stays there)."""
        self.tracking = False
        if self._hold_at is None:
            self._hold_at = np.array(self.plant.joint_state()[0], dtype=float)
            self.applied = (self._hold_at, np.zeros_like(self._hold_at))
            self.plant.set_joint_targets(self._hold_at, np.zeros_like(self._hold_at))

    def _send(self, now_s: float) -> None:
        q, qd = self.plant.joint_state()
        flags = ControllerFlags.TRACKING if self.tracking else ControllerFlags.HOLDING
        if self.watchdog_tripped:
            flags |= ControllerFlags.WATCHDOG
        if self.fault:
            flags |= ControllerFlags.FAULT
        state = ControllerState(round(now_s * 1e6), self._answered, flags, tuple(float(v) for v in q),
                                tuple(float(v) for v in qd))
        self.peer.write(encode_state(state, self._seq))
        self._seq = (self._seq + 1) & 0xFFFF
