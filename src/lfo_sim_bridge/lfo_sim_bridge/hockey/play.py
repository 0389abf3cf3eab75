"""A game of air hockey, the scripted person against the baseline, in one process: no ROS, no rendering.

The same objects the node graph runs, wired as the graph wires them: the simulated cell
(:class:`~lfo_sim_bridge.hockey.cell.SimulatedHockeyCell`: physics, rules, the person, the joint
controller emulator), the real :class:`~lfo_primitives_ros.hockey.arm_driver.ArmDriverCore` answering
every STATE frame through the protocol's bytes on an in-memory peer, and the real
:class:`~lfo_primitives_ros.hockey.baseline.BaselinePlayer` planning from the puck at every camera
frame (60 Hz). In place of the camera and tracker the player gets the true puck of the frame, its
plan reaching the driver ``latency_s`` later (``hockey_sim``'s ``sync_latency_s``), optionally with
the tracker's position noise; it knows its paddle from the driver's forward kinematics, as the
baseline node does from ``/hockey/paddle_state``. Without sightings its last plan is sent again
every ``resend_period_s``, and a puck unseen for ``puck_timeout_s`` is planned for as gone (both the
baseline node's). Seeded: a game is its seed's.

It is the base of experiments on the hockey cell: the person's rate of shots, the baseline's blocks.
"""

from __future__ import annotations

import functools
import math
import time
from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from lfo_msgs_py.config import resolve_config_path
from lfo_primitives_ros.devices.framing import FrameDecoder
from lfo_primitives_ros.hockey.arm_driver import ArmDriverCore, ArmDriverParams, PaddleTrajectory, Workspace
from lfo_primitives_ros.hockey.arm_protocol import ARM_FORMAT
from lfo_primitives_ros.hockey.baseline import BaselineParams, BaselinePlayer
from lfo_primitives_ros.hockey.humanoid import Humanoid
from lfo_primitives_ros.hockey.kinematics import ArmKinematics, Reachability
from lfo_primitives_ros.hockey.puck_model import PuckBelief, PuckModel
from lfo_primitives_ros.hockey.table import Table, load_table
from lfo_sim_bridge.device_link import MemoryPeer
from lfo_sim_bridge.hockey.cell import CellParams, SimulatedHockeyCell
from lfo_sim_bridge.hockey.rules import PERSON, ROBOT

__all__ = ['GameResult', 'PlayParams', 'arm_model', 'play_game']


@dataclass(frozen=True, kw_only=True)
class PlayParams:
    duration_s: float = 60.0
    cell: CellParams = field(default_factory=CellParams)
    driver: ArmDriverParams = field(default_factory=ArmDriverParams)
    baseline: BaselineParams | None = None
    """None: the defaults, with the table's puck decay in its model (as the baseline node makes it)."""
    latency_s: float = 0.008
    """From a camera frame to the plan made of it reaching the driver (s)."""
    vision_noise_m: float = 0.0
    """Standard deviation of the puck's seen position on each axis (m); the velocity is the truth's."""
    puck_timeout_s: float = 0.5
    resend_period_s: float = 0.05


@dataclass(frozen=True, kw_only=True)
class GameResult:
    seed: int
    duration_s: float
    score: dict[str, int]
    """Goals by scorer: ``robot`` and ``person``."""
    shots: Counter[str]
    """The person's strikes by kind (straight_shot, bank_shot, slow_puck), as the simulator saw them taken."""
    intents: Counter[str]
    """The person's intent labels by kind (each started primitive once)."""
    robot_touches: Counter[str]
    """The robot paddle's touches of the puck: ``block`` (it came at the goal) and ``return``."""
    events: Counter[str]
    """Game events by kind: served, goal, stuck (re-served after 15 s on one half), off_table."""
    plans: Counter[str]
    """The baseline's plans by mode (guard, block, set, strike)."""
    wall_s: float

    @property
    def person_shots(self) -> int:
        return self.shots['straight_shot'] + self.shots['bank_shot']

    def per_minute(self, count: float) -> float:
        return count * 60.0 / self.duration_s


@functools.cache
def arm_model(urdf: str, params: ArmDriverParams) -> tuple[Humanoid, ArmKinematics, Reachability]:
    """The humanoid, its kinematics and the driver's reachable workspace map: computed once per process (seconds)."""
    humanoid = Humanoid(urdf)
    kinematics = ArmKinematics(humanoid)
    return humanoid, kinematics, Workspace(params, kinematics).reachability


def play_game(seed: int, params: PlayParams | None = None, *, table: Table | None = None,
              urdf: str | Path | None = None) -> GameResult:
    """``params.duration_s`` of simulated play from the first serve (the person's, by default)."""
    p = params or PlayParams()
    table = table or load_table(resolve_config_path('hockey/table.yaml'))
    urdf = str(urdf or resolve_config_path('hockey/humanoid.urdf'))
    humanoid, kinematics, reachability = arm_model(urdf, p.driver)
    peer = MemoryPeer()
    cell = SimulatedHockeyCell(table, urdf, peer, camera=None, params=p.cell, seed=seed)
    core = ArmDriverCore(humanoid, p.driver, kinematics=kinematics, reachability=reachability)
    player = BaselinePlayer(table, p.baseline or BaselineParams(
        model=PuckModel(half_width=table.width / 2 - table.puck_radius, damping=table.puck_decay_per_s)))
    decoder = FrameDecoder(ARM_FORMAT, datagrams=True)
    rng = np.random.default_rng(seed + 3)
    plans: Counter[str] = Counter()
    due: list[tuple[float, PuckBelief | None]] = []
    """Sightings whose plans are still on their way to the driver: (time they arrive, the puck seen)."""
    puck: PuckBelief | None = None
    seen_s = sent_s = -math.inf

    def send(now_s: float) -> None:
        nonlocal sent_s
        position = core.paddle_state().position
        points = player.plan(puck, (float(position[0]), float(position[1])))
        core.command(PaddleTrajectory.from_points(points))
        plans[player.mode] += 1
        sent_s = now_s

    started = time.perf_counter()
    end_s = p.duration_s
    enabled = False
    while cell.time_s < end_s:
        _, snapshot = cell.step()
        for datagram in peer.to_driver:
            for frame in decoder.feed(datagram):
                peer.to_controller.append(core.on_state(frame))
        peer.to_driver.clear()
        if not enabled and core.link_up:
            reason = core.enable()
            if reason is not None:
                raise RuntimeError(reason)
            enabled = True
        now_s = cell.time_s
        if snapshot is not None and snapshot.puck is not None:
            s = snapshot.puck
            noise = rng.normal(0.0, p.vision_noise_m, 2) if p.vision_noise_m > 0 else (0.0, 0.0)
            due.append((snapshot.time_s + p.latency_s, PuckBelief(s.x + noise[0], s.y + noise[1], s.vx, s.vy)))
        if due and due[0][0] <= now_s + 1e-9:
            at_s, puck = due.pop(0)
            seen_s = at_s
            send(now_s)
        elif enabled and now_s - sent_s >= p.resend_period_s:
            if now_s - seen_s > p.puck_timeout_s:
                puck = None
            send(now_s)
    rules = cell.rules
    return GameResult(seed=seed, duration_s=cell.time_s, score={ROBOT: rules.score[ROBOT], PERSON: rules.score[PERSON]},
                      shots=cell.shots(), intents=Counter(i.kind for i in cell.person.intents),
                      robot_touches=Counter(cell.record.robot_touches), events=Counter(cell.record.events),
                      plans=plans, wall_s=time.perf_counter() - started)

