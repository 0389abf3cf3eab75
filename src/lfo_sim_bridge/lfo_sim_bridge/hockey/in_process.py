"""The hockey cell and the arm driver in one process: the real arm, or a fast kinematic stand-in for it.

Games and drills in one process (``play.py``, ``experiment.py``, tests) run the same objects the node
graph runs. :class:`InProcessHockey`: every STATE frame the simulated joint controller sends is
decoded and answered by :class:`~lfo_primitives_ros.hockey.arm_driver.ArmDriverCore`, and its
SETPOINTS go back to the controller emulator, exactly as over UDP; the driver is enabled as soon as
the link is up (it homes first if it must). That costs about a millisecond of inverse kinematics per
2 ms period, so it runs near real time.

:class:`KinematicHockey` is the harness's fast path: the same cell, person and puck physics, the same
driver core taking the same commands and shaping the paddle's reference the same way (workspace,
speed and acceleration limits, the arm's acceleration where the paddle is, edge braking, braking to a
command's stop), but no arm: a mallet on stiff planar servos (the arm's servo bandwidth) follows the
reference. What it leaves out: the joints' own limits (the driver scales a step the joints cannot make
and brakes flat where the path turns too sharply; counted as ``shaping_limited`` on the real arm), the
arm's dynamics under its servos, and the arm's mass in an impact (a 0.5 kg mallet instead). The arm's
acceleration where the paddle is comes from a map of the reach grid's postures (the real driver uses
its current posture, which the arm's redundancy makes differ a little).
"""

from __future__ import annotations

import functools
import math
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from lfo_msgs_py.values import GameEvent, PaddlePoint
from lfo_primitives_ros.devices.framing import FrameDecoder
from lfo_primitives_ros.hockey.arm_driver import ArmDriverCore, ArmDriverParams, Mode, PaddleTrajectory, Workspace
from lfo_primitives_ros.hockey.arm_protocol import ARM_FORMAT
from lfo_primitives_ros.hockey.humanoid import Humanoid
from lfo_primitives_ros.hockey.kinematics import ArmKinematics, Reachability
from lfo_primitives_ros.hockey.table import Table
from lfo_sim_bridge.device_link import MemoryPeer
from lfo_sim_bridge.hockey.cell import CellParams, SimulatedHockeyCell, Snapshot

__all__ = ['PLANTS', 'InProcessHockey', 'KinematicArm', 'KinematicHockey', 'arm_model', 'capacity_map']


@functools.cache
def arm_model(urdf: str, params: ArmDriverParams) -> tuple[Humanoid, ArmKinematics, Reachability]:
    """The humanoid, its kinematics and the driver's reachable workspace map: computed once per process (seconds)."""
    humanoid = Humanoid(urdf)
    kinematics = ArmKinematics(humanoid)
    return humanoid, kinematics, Workspace(params, kinematics).reachability


class InProcessHockey:
    """One controller period per :meth:`step`: the cell steps, the driver answers its STATE frame."""

    def __init__(self, table: Table, urdf: str | Path, *, seed: int, cell: CellParams | None = None,
                 driver: ArmDriverParams | None = None) -> None:
        driver = driver or ArmDriverParams()
        humanoid, kinematics, reachability = arm_model(str(urdf), driver)
        self.peer = MemoryPeer()
        self.cell = SimulatedHockeyCell(table, urdf, self.peer, camera=None, params=cell, seed=seed)
        self.core = ArmDriverCore(humanoid, driver, kinematics=kinematics, reachability=reachability)
        self._decoder = FrameDecoder(ARM_FORMAT, datagrams=True)
        self.enabled = False

    @property
    def time_s(self) -> float:
        return self.cell.time_s

    def step(self, until_s: float = math.inf) -> tuple[list[GameEvent], Snapshot | None]:
        """One controller period; the period's game events and the camera frame's scene if one fell in it.

        Always one (``until_s`` bounds :class:`KinematicHockey`'s steps of several): the real driver answers every
        STATE frame."""
        events, snapshot = self.cell.step()
        peer, core = self.peer, self.core
        for datagram in peer.to_driver:
            for frame in self._decoder.feed(datagram):
                peer.to_controller.append(core.on_state(frame))
        peer.to_driver.clear()
        if not self.enabled and core.link_up:
            reason = core.enable()
            if reason is not None:
                raise RuntimeError(reason)
            self.enabled = True
        return events, snapshot

    def paddle(self) -> tuple[float, float]:
        """The paddle's position from the driver's forward kinematics (what ``/hockey/paddle_state`` says)."""
        position = self.core.paddle_state().position
        return float(position[0]), float(position[1])

    def command(self, points: Sequence[PaddlePoint]) -> str | None:
        """A paddle command to the driver; why it was rejected, or None."""
        return self.core.command(PaddleTrajectory.from_points(points))

    @property
    def clamped(self) -> int:
        """Command points the driver had to move into the workspace."""
        return self.core.clamped_targets


class KinematicArm(ArmDriverCore):
    """The arm driver's paddle reference without the arm: commands taken and shaped as the driver does, no joints.

    ``capacity`` is :func:`capacity_map` of the same model and parameters (computed once per process, as the
    reach is: 0.15 s, more than a drill's whole simulation).
    """

    def __init__(self, humanoid: Humanoid, params: ArmDriverParams, kinematics: ArmKinematics,
                 reachability: Reachability, capacity: list[list[float]]) -> None:
        super().__init__(humanoid, params, kinematics=kinematics, reachability=reachability)
        self._capacity = capacity

    def start(self, x: float, y: float) -> None:
        """At rest at (x, y), following commands (the real arm after enabling)."""
        cx, cy, _ = self.workspace.clamp(x, y)
        self.reference, self.reference_velocity = np.array([cx, cy]), np.zeros(2)
        self.link_up, self.mode = True, Mode.AGENT

    def tick(self, dt: float) -> bool:
        """One controller period of the reference; whether it moved (at rest where its target is, it cannot: a tick
        there would find the same point, so none is computed)."""
        self.time_s += dt
        target = self._target()
        reference_x, reference_y = self.reference.tolist()
        if target[0] == reference_x and target[1] == reference_y and target[2] == target[3] == 0.0 \
                and not self.reference_velocity.any():
            return False
        x, y, _ = self._shape(dt, *target)
        self.reference_velocity = np.array([(x - reference_x) / dt, (y - reference_y) / dt])
        self.reference = np.array([x, y])
        return True

    def resting(self) -> bool:
        """Whether the reference stays where it is until the next command: its last tick left it at rest on its target,
        and that target is where its command ends (or there is none)."""
        sampler = self._sampler
        return not self.reference_velocity.any() and \
            (sampler is None or self.time_s - sampler.start_s >= sampler.times[-1])

    def rest(self, dt: float, periods: int) -> None:
        """``periods`` ticks of a reference that is :meth:`resting`: only the time moves (and a command times out)."""
        for _ in range(periods):
            self.time_s += dt
        self._target()

    def _reachable_acceleration(self) -> float:
        r = self.workspace.reachability
        x, y = self.reference.tolist()
        i = min(max(round((x - r.x_range[0]) / r.spacing), 0), len(self._capacity) - 1)
        j = min(max(round((y - r.y_range[0]) / r.spacing), 0), len(self._capacity[0]) - 1)
        return self._capacity[i][j]


@functools.cache
def capacity_map(urdf: str, params: ArmDriverParams) -> list[list[float]]:
    """The paddle acceleration the arm has at each node of the reach grid (its mapped posture), the nearest
    reached node's where it was not reached: [i][j] as the grid's (xs[i], ys[j])."""
    humanoid, kinematics, reachability = arm_model(urdf, params)
    arm = ArmDriverCore(humanoid, params, kinematics=kinematics, reachability=reachability)
    r = reachability
    reached = np.argwhere(r.reached)
    values = np.array([arm._paddle_acceleration(r.postures[i, j]) for i, j in reached])
    grid = np.indices(r.reached.shape).reshape(2, -1).T
    nearest = np.argmin(((grid[:, None, :] - reached[None, :, :]) ** 2).sum(axis=2), axis=1)
    return values[nearest].reshape(r.reached.shape).tolist()


class KinematicHockey:
    """The cell with a mallet for the arm, driven by :class:`KinematicArm`: :class:`InProcessHockey`'s interface."""

    def __init__(self, table: Table, urdf: str | Path, *, seed: int, cell: CellParams | None = None,
                 driver: ArmDriverParams | None = None) -> None:
        driver = driver or ArmDriverParams()
        humanoid, kinematics, reachability = arm_model(str(urdf), driver)
        self.cell = SimulatedHockeyCell(table, None, None, camera=None, params=cell, seed=seed)
        self.core = KinematicArm(humanoid, driver, kinematics, reachability, capacity_map(str(urdf), driver))
        _, rest = kinematics.paddle_pose(kinematics.rest)
        self.core.start(float(rest[0]), float(rest[1]))
        self.cell.physics.place_robot_paddle(*self.core.reference.tolist())
        self.enabled = True

    @property
    def time_s(self) -> float:
        return self.cell.time_s

    def step(self, until_s: float = math.inf) -> tuple[list[GameEvent], Snapshot | None]:
        """One controller period; while the paddle rests and nothing else can happen that the caller would see before
        the next camera frame, the periods up to that frame's (:meth:`SimulatedHockeyCell.step_quietly`), ending no
        later than ``until_s``."""
        cell, core = self.cell, self.core
        events, snapshot = cell.step()
        if core.tick(cell.period_s):
            cell.physics.set_robot_paddle_target(*core.reference.tolist(), *core.reference_velocity.tolist())
        elif snapshot is None and not events and core.resting():
            periods = cell.quiet_periods(until_s)
            if periods:
                events, snapshot = cell.step_quietly(periods)
                core.rest(cell.period_s, periods)
        return events, snapshot

    def paddle(self) -> tuple[float, float]:
        """The mallet's position (what the arm's forward kinematics would say)."""
        paddle = self.cell.physics.robot_paddle()
        return paddle.x, paddle.y

    def command(self, points: Sequence[PaddlePoint]) -> str | None:
        return self.core.command(PaddleTrajectory.from_points(points))

    @property
    def clamped(self) -> int:
        return self.core.clamped_targets


PLANTS: dict[str, type[InProcessHockey] | type[KinematicHockey]] = {'arm': InProcessHockey, 'kinematic': KinematicHockey}
"""The robot's paddle in one process, by name: the humanoid's arm through the real driver, or the kinematic stand-in."""
