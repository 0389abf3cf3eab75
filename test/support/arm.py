"""For the arm driver's tests: the driver core, the emulated joint controller and a plant, in one process.

The bytes between driver and controller are the protocol's, passed through an in-memory peer instead
of a socket, so a test steps the whole loop at the controller's 500 Hz in simulated time and counts.
"""

from __future__ import annotations

import math
import select
import threading
import time
from pathlib import Path

import numpy as np

from lfo_primitives_ros.devices.framing import FrameDecoder
from lfo_primitives_ros.hockey.arm_driver import ArmDriverCore, ArmDriverParams, PaddleTrajectory
from lfo_primitives_ros.hockey.arm_protocol import ARM_FORMAT, STATE_PERIOD_S, JointSetpoints
from lfo_primitives_ros.hockey.humanoid import Humanoid
from lfo_primitives_ros.hockey.kinematics import ArmKinematics, Reachability
from lfo_sim_bridge.device_link import MemoryPeer, PeerTap, UdpPeer
from lfo_sim_bridge.hockey.joint_controller import JointControllerEmulator
from lfo_sim_bridge.hockey.physics import HockeyPhysics
from lfo_sim_bridge.hockey.play import arm_model

__all__ = ['URDF', 'ControllerThread', 'IdealServos', 'Loop', 'MemoryPeer', 'SimulatedArm', 'enabled_loop', 'fuzz', 'humanoid',
           'kinematics', 'reachability']

URDF = Path(__file__).resolve().parents[2] / 'config' / 'hockey' / 'humanoid.urdf'


def humanoid() -> Humanoid:
    return arm_model(str(URDF), ArmDriverParams())[0]


def kinematics() -> ArmKinematics:
    return arm_model(str(URDF), ArmDriverParams())[1]


def reachability() -> Reachability:
    """The default driver's workspace map, computed once per test process (a few seconds)."""
    return arm_model(str(URDF), ArmDriverParams())[2]


class IdealServos:
    """A plant whose joints are exactly at their set-points: what the driver commanded is the ground truth."""

    def __init__(self, q: np.ndarray) -> None:
        self.q = np.array(q, dtype=float)
        self.qd = np.zeros_like(self.q)

    def set_joint_targets(self, q: np.ndarray, qd: np.ndarray) -> None:
        self.q, self.qd = np.array(q, dtype=float), np.array(qd, dtype=float)

    def joint_state(self) -> tuple[np.ndarray, np.ndarray]:
        return self.q.copy(), self.qd.copy()

    def step(self, duration_s: float) -> None:
        pass


def rest_configuration() -> np.ndarray:
    """All nine joints: head at zero, the arm at the kinematics' rest posture (paddle flat on the table)."""
    q = np.zeros(len(humanoid().joint_names))
    q[humanoid().index(kinematics().limits.names)] = kinematics().rest
    return q


class SimulatedArm:
    """HockeyPhysics (MuJoCo, PD servos) as the controller's plant, recording its ground truth after every period."""

    def __init__(self, physics: HockeyPhysics) -> None:
        self.physics = physics
        physics.set_joint_positions(rest_configuration())
        self.samples: list[tuple[float, np.ndarray, np.ndarray, float]] = []
        """(time, measured q, measured qd, the paddle site's height above the surface) after each step."""

    def set_joint_targets(self, q: np.ndarray, qd: np.ndarray) -> None:
        self.physics.set_joint_targets(q, qd)

    def joint_state(self) -> tuple[np.ndarray, np.ndarray]:
        return self.physics.joint_state()

    def step(self, duration_s: float) -> None:
        self.physics.step(duration_s)
        q, qd = self.physics.joint_state()
        self.samples.append((self.physics.time_s, q, qd, self.physics.robot_paddle().z))


class Loop:
    """Driver core, controller emulator and plant stepped together at the controller's period."""

    def __init__(self, plant=None, params: ArmDriverParams | None = None) -> None:
        self.plant = plant if plant is not None else IdealServos(rest_configuration())
        self.peer = MemoryPeer()
        self.controller = JointControllerEmulator(self.peer, self.plant)
        self.core = ArmDriverCore(humanoid(), params, kinematics=kinematics(), reachability=reachability())
        self.decoder = FrameDecoder(ARM_FORMAT, datagrams=True)
        self.time_s = 0.0
        self.driver_answers = True
        """False: the driver is silent (a host that stopped), the controller's watchdog must act."""
        self.applied: list[tuple[float, np.ndarray, np.ndarray]] = []
        """(time, q, qd) the controller gave the plant each period."""

    def tick(self) -> None:
        self.controller.step(self.time_s)
        if self.controller.applied is not None:
            self.applied.append((self.time_s, *self.controller.applied))
        for datagram in self.peer.to_driver:
            for frame in self.decoder.feed(datagram):
                reply = self.core.on_state(frame)
                if self.driver_answers and self.peer.connected:
                    self.peer.to_controller.append(reply)
        self.peer.to_driver.clear()
        self.plant.step(STATE_PERIOD_S)
        self.time_s = round(self.time_s + STATE_PERIOD_S, 9)

    def run(self, seconds: float) -> None:
        for _ in range(round(seconds / STATE_PERIOD_S)):
            self.tick()


class _RecordingPeer(PeerTap):
    """A UdpPeer that keeps every SETPOINTS frame the controller reads from it (with the wall time it arrived)."""

    def __init__(self, peer: UdpPeer) -> None:
        super().__init__(peer)
        self.decoder = FrameDecoder(ARM_FORMAT, datagrams=True)
        self.received: list[tuple[float, JointSetpoints]] = []

    def read(self) -> bytes:
        data = self.peer.read()
        if data:
            now = time.monotonic()
            self.received.extend((now, f) for f in self.decoder.feed(data)
                                 if isinstance(f, JointSetpoints))
        return data


class ControllerThread:
    """The emulated joint controller on a UDP port of this machine, on a thread of its own, for a real ``arm_driver``.

    ``realtime``: STATE every 2 ms of wall time (what the real controller does; for timing the
    driver), answers read as they arrive. Otherwise lockstep: each period waits for the driver's answer (at most 50 ms) and then
    goes on, so simulated time runs as fast as the driver answers and a busy machine delays the
    loop but never makes it skip. ``peer.received`` is every SETPOINTS frame the controller read.
    """

    def __init__(self, *, realtime: bool = False) -> None:
        self.peer = _RecordingPeer(UdpPeer('127.0.0.1', 0))
        self.plant = IdealServos(rest_configuration())
        self.controller = JointControllerEmulator(self.peer, self.plant)
        self.realtime = realtime
        self.now_s = 0.0
        self.sent_at: dict[int, float] = {}
        """time_us of each STATE -> the wall time it was sent (realtime only)."""
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, name='joint_controller', daemon=True)

    @property
    def address(self) -> str:
        return self.peer.address

    def __enter__(self) -> ControllerThread:
        self._thread.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self._stop.set()
        self._thread.join(5.0)
        self.peer.close()

    def _run(self) -> None:
        start = time.monotonic()
        while not self._stop.is_set():
            if self.realtime:
                self.sent_at[round(self.now_s * 1e6)] = time.monotonic()
                self.controller.step(self.now_s)  # sends the STATE due now
                self.now_s = round(self.now_s + STATE_PERIOD_S, 6)
                while (left := start + self.now_s - time.monotonic()) > 0:
                    fileno = self.peer.fileno()
                    if fileno is None or not select.select([fileno], [], [], left)[0]:
                        break
                    self.controller.step(self.now_s - STATE_PERIOD_S)  # reads the answer the moment it comes
                continue
            self.controller.step(self.now_s)
            fileno = self.peer.fileno()
            if fileno is None:
                time.sleep(STATE_PERIOD_S)
            else:
                select.select([fileno], [], [], 0.05)
            self.now_s = round(self.now_s + STATE_PERIOD_S, 6)


def enabled_loop(plant: IdealServos | SimulatedArm | None = None) -> Loop:
    loop = Loop(plant)
    loop.run(0.02)
    assert loop.core.enable() is None
    return loop


def fuzz(loop: Loop, commands: int, seed: int) -> None:
    """Random, NaN, huge, out-of-reach, wrong-length commands, some in bursts at 1 kHz, 2-6 ms apart otherwise."""
    rng = np.random.default_rng(seed)
    sent = 0
    while sent < commands:
        kind = rng.integers(0, 6)
        n = int(rng.integers(1, 5))
        times = np.cumsum(rng.uniform(0.005, 0.15, n))
        positions = rng.uniform([-1.2, -0.7], [0.3, 0.7], (n, 2))
        velocities = rng.uniform(-4, 4, (n, 2))
        if kind == 1:
            positions[rng.integers(0, n)] = [math.nan, 0.0]
        elif kind == 2:
            positions *= 1e6
        elif kind == 3:
            velocities = velocities[:-1] if n > 1 else np.zeros((0, 2))
        elif kind == 4:
            positions = rng.uniform([-0.92, -0.46], [-0.52, 0.33], (n, 2))
        loop.core.command(PaddleTrajectory(times, positions, velocities))
        sent += 1
        if kind == 5:  # a burst at 1 kHz: two commands each controller period
            loop.core.command(PaddleTrajectory(times, positions, velocities))
            sent += 1
            loop.tick()
        else:
            loop.run(0.002 * int(rng.integers(1, 4)))
    loop.run(0.3)
