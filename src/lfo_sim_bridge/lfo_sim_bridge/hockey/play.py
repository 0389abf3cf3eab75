"""A game of air hockey, the scripted person against a robot player (the baseline, the agent), in one process: no ROS.

The same objects the node graph runs, wired as the graph wires them: the simulated cell
(:class:`~lfo_sim_bridge.hockey.cell.SimulatedHockeyCell`: physics, rules, the person, the joint
controller emulator), the real :class:`~lfo_primitives_ros.hockey.arm_driver.ArmDriverCore` answering
every STATE frame through the protocol's bytes on an in-memory peer, and a robot player planning from
the puck at every camera frame (60 Hz): by default the real
:class:`~lfo_primitives_ros.hockey.baseline.BaselinePlayer`, or any :class:`RobotPlayer` (the
agent's loop, ``lfo_sim_bridge.hockey.experiment``). In place of the camera and tracker the player
gets the true puck of the frame, its
plan reaching the driver ``latency_s`` later (``hockey_sim``'s ``sync_latency_s``), optionally with
the tracker's position noise; it knows its paddle from the driver's forward kinematics, as the
baseline node does from ``/hockey/paddle_state``. Without sightings its last plan is sent again
every ``resend_period_s``, and a puck unseen for ``puck_timeout_s`` is planned for as gone (both the
baseline node's). Seeded: a game is its seed's.

It is the base of experiments on the hockey cell: the person's rate of shots, the baseline's blocks,
the agent's games. With ``PlayParams.tally`` the game's result also holds the robot's shots, their
crossings of the person's goal line and its saves, from ground truth (:mod:`lfo_sim_bridge.hockey.tally`).
"""

from __future__ import annotations

import math
import time
from collections import Counter
from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Protocol

import numpy as np

from lfo_msgs_py.config import resolve_config_path
from lfo_msgs_py.values import GameEvent, PaddlePoint
from lfo_primitives_ros.hockey.arm_driver import ArmDriverParams
from lfo_primitives_ros.hockey.baseline import BaselineParams, BaselinePlayer
from lfo_primitives_ros.hockey.puck_model import PuckBelief, PuckModel
from lfo_primitives_ros.hockey.table import Table, load_table
from lfo_sim_bridge.hockey.cell import CellParams
from lfo_sim_bridge.hockey.in_process import PLANTS, arm_model
from lfo_sim_bridge.hockey.rules import PERSON, ROBOT
from lfo_sim_bridge.hockey.tally import RobotTally, tally_robot

__all__ = ['BaselineRobot', 'GameResult', 'PlayParams', 'RobotPlayer', 'arm_model', 'baseline_robot', 'play_game']


class RobotPlayer(Protocol):
    """What plays the robot's end: paddle points from the puck as seen (None: not seen) and the paddle (x, y)."""

    @property
    def mode(self) -> str:
        """What its last plan did (counted per plan)."""
        ...

    def plan(self, now_s: float, puck: PuckBelief | None, paddle: tuple[float, float]) -> Sequence[PaddlePoint] | None:
        """The paddle's points from now (None: send nothing, the driver's watchdog stops the arm)."""
        ...

    def doing(self, time_s: float) -> tuple[str, float | None]:
        """What it was doing at ``time_s`` of the game (a kind), and where it aimed on the person's goal line (m)."""
        ...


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
    plant: str = 'arm'
    """``arm``: the humanoid's arm through the real driver (near real time); ``kinematic``: the driver's paddle
    reference on a mallet (:class:`~lfo_sim_bridge.hockey.in_process.KinematicHockey`, several times faster)."""
    tally: bool = False
    """Keep every impact and game event and tally the robot's shots and saves from them (``GameResult.robot``)."""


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
    """The robot player's plans by mode (the baseline's guard, block, set, strike; the agent's kinds)."""
    wall_s: float
    robot: RobotTally | None = None
    """The robot's shots and saves (with ``PlayParams.tally``)."""
    clamped: int = 0
    """Paddle points the driver had to move into the workspace (a player asking for the unreachable)."""

    @property
    def person_shots(self) -> int:
        return self.shots['straight_shot'] + self.shots['bank_shot']

    def per_minute(self, count: float) -> float:
        return count * 60.0 / self.duration_s


class BaselineRobot:
    """The hand-written baseline as a :class:`RobotPlayer`: its plan from every sighting."""

    def __init__(self, player: BaselinePlayer) -> None:
        self.player = player

    @property
    def mode(self) -> str:
        return self.player.mode

    def plan(self, now_s: float, puck: PuckBelief | None, paddle: tuple[float, float]) -> Sequence[PaddlePoint]:
        return self.player.plan(puck, paddle)

    def doing(self, time_s: float) -> tuple[str, float | None]:
        return 'return', None


def baseline_robot(table: Table, params: BaselineParams | None = None) -> BaselineRobot:
    """The baseline as the ``hockey_baseline`` node makes it: the table's puck decay in its model unless given one."""
    return BaselineRobot(BaselinePlayer(table, params or BaselineParams(
        model=PuckModel(half_width=table.width / 2 - table.puck_radius, damping=table.puck_decay_per_s))))


def play_game(seed: int, params: PlayParams | None = None, *, table: Table | None = None,
              urdf: str | Path | None = None, robot: RobotPlayer | None = None) -> GameResult:
    """``params.duration_s`` of simulated play from the first serve (the person's, by default); ``robot``: the baseline.

    The player is asked for a plan at every sighting and, without one, every ``resend_period_s`` with
    the last puck seen (the same object: a player can tell a resend) or, after ``puck_timeout_s``, None.
    """
    p = params or PlayParams()
    table = table or load_table(resolve_config_path('hockey/table.yaml'))
    urdf = str(urdf or resolve_config_path('hockey/humanoid.urdf'))
    cell_params = replace(p.cell, keep_contacts=True) if p.tally else p.cell
    plant = PLANTS[p.plant]
    hockey = plant(table, urdf, seed=seed, cell=cell_params, driver=p.driver)
    cell = hockey.cell
    player = robot or baseline_robot(table, p.baseline)
    rng = np.random.default_rng(seed + 3)
    plans: Counter[str] = Counter()
    events: list[GameEvent] = []
    due: list[tuple[float, PuckBelief]] = []
    """Sightings whose plans are still on their way to the driver: (time they arrive, the puck seen)."""
    puck: PuckBelief | None = None
    seen_s = sent_s = -math.inf

    def send(now_s: float) -> None:
        nonlocal sent_s
        points = player.plan(now_s, puck, hockey.paddle())
        if points:
            hockey.command(points)
        plans[player.mode] += 1
        sent_s = now_s

    started = time.perf_counter()
    while cell.time_s < p.duration_s:
        happened, snapshot = hockey.step()
        if p.tally:
            events.extend(happened)
        now_s = cell.time_s
        if snapshot is not None and snapshot.puck is not None:
            s = snapshot.puck
            noise = rng.normal(0.0, p.vision_noise_m, 2) if p.vision_noise_m > 0 else (0.0, 0.0)
            due.append((snapshot.time_s + p.latency_s, PuckBelief(s.x + noise[0], s.y + noise[1], s.vx, s.vy)))
        if due and due[0][0] <= now_s + 1e-9:
            at_s, puck = due.pop(0)
            seen_s = at_s
            send(now_s)
        elif hockey.enabled and now_s - sent_s >= p.resend_period_s:
            if now_s - seen_s > p.puck_timeout_s:
                puck = None
            send(now_s)
    rules = cell.rules
    tally = tally_robot(table, cell.record.contacts, events, kind_at=player.doing) if p.tally else None
    return GameResult(seed=seed, duration_s=cell.time_s, score={ROBOT: rules.score[ROBOT], PERSON: rules.score[PERSON]},
                      shots=cell.shots(), intents=Counter(i.kind for i in cell.person.intents),
                      robot_touches=Counter(cell.record.robot_touches), events=Counter(cell.record.events),
                      plans=plans, wall_s=time.perf_counter() - started, robot=tally, clamped=hockey.clamped)
