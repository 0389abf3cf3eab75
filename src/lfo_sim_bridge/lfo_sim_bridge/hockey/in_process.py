"""The hockey cell and the real arm driver in one process, wired through the joint controller protocol's bytes.

Games and drills in one process (``play.py``, ``experiment.py``, tests) run the same objects the node
graph runs: every STATE frame the simulated joint controller sends is decoded and answered by
:class:`~lfo_primitives_ros.hockey.arm_driver.ArmDriverCore`, and its SETPOINTS go back to the
controller emulator, exactly as over UDP. The driver is enabled as soon as the link is up (it homes
first if it must). Nothing here plays: a player commands the paddle through :meth:`InProcessHockey.command`.
"""

from __future__ import annotations

import functools
from collections.abc import Sequence
from pathlib import Path

from lfo_msgs_py.values import GameEvent, PaddlePoint
from lfo_primitives_ros.devices.framing import FrameDecoder
from lfo_primitives_ros.hockey.arm_driver import ArmDriverCore, ArmDriverParams, PaddleTrajectory, Workspace
from lfo_primitives_ros.hockey.arm_protocol import ARM_FORMAT
from lfo_primitives_ros.hockey.humanoid import Humanoid
from lfo_primitives_ros.hockey.kinematics import ArmKinematics, Reachability
from lfo_primitives_ros.hockey.table import Table
from lfo_sim_bridge.device_link import MemoryPeer
from lfo_sim_bridge.hockey.cell import CellParams, SimulatedHockeyCell, Snapshot

__all__ = ['InProcessHockey', 'arm_model']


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

    def step(self) -> tuple[list[GameEvent], Snapshot | None]:
        """One controller period; the period's game events and the camera frame's scene if one fell in it."""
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
