"""Shot drills: one shot taken alone at a puck put down at rest, the person's mallet out of the way, one controller.

The same seeded drills measure the shot controllers with any environment models (``hockey_experiment``'s
accuracy table, the practice harness's 500 shots of a kind), so :func:`drills` draws the same targets and
pucks for a seed whichever kinds are asked for. :func:`shot_drill` hands its ``observer`` the true scene at
every camera frame from the puck put down on, which is what a practising learner sees of the robot's own shot.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Collection
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from lfo_msgs_py.values import GameEvent, GameEventKind, PaddleTrajectory
from lfo_primitives_ros.framework.agent import Agent
from lfo_primitives_ros.framework.stepping import Controller
from lfo_primitives_ros.hockey.table import Table
from lfo_primitives_ros.hockey.task import SHOT_KINDS, Observation
from lfo_sim_bridge.hockey.cell import CellParams, Snapshot, hand_aside
from lfo_sim_bridge.hockey.in_process import PLANTS
from lfo_sim_bridge.hockey.rules import ROBOT, RulesParams
from lfo_sim_bridge.hockey.tally import RobotShot, first_shot_settled, tally_robot

__all__ = ['Drill', 'drill_shots', 'drills', 'shot_drill']

@dataclass(frozen=True, slots=True, kw_only=True)
class Drill:
    """One shot taken alone: the puck put down at rest, the person's mallet out of the way, one controller."""

    kind: str
    sub_goal: dict[str, float]
    puck: tuple[float, float]
    seed: int


_PADDLE_AT_REST = (-0.75, -0.1)
"""Where the paddle is at the arm's rest posture (m): a drill's puck is put down clear of it."""


def drills(count: int, *, seed: int, kinds: Collection[str] = SHOT_KINDS) -> list[Drill]:
    """``count`` shots of each of ``kinds`` at pucks at rest in the reach, at targets across the goal mouth.

    Every kind is drawn from the seed's one stream whether asked for or not, so a kind's drills (targets,
    pucks, seeds) are the same alone as beside the others.
    """
    unknown = set(kinds) - set(SHOT_KINDS)
    if unknown:
        raise ValueError(f'drills are shots ({", ".join(SHOT_KINDS)}), not {", ".join(sorted(unknown))}')
    rng = np.random.default_rng(seed)
    out = []
    for i in range(count):
        for k, kind in enumerate(SHOT_KINDS):
            puck = (-0.75, -0.1)
            while math.dist(puck, _PADDLE_AT_REST) < 0.12:  # not on the paddle at rest
                puck = (float(rng.uniform(-0.72, -0.62)), float(rng.uniform(-0.25, 0.05)))
            goal = {'target_y': float(rng.uniform(-0.08, 0.08)), 'speed': float(rng.uniform(1.4, 2.0))}
            if kind == 'bank_shot':
                side = 1 if i % 2 else -1
                goal |= {'rim_x': 0.0, 'rim_y': side * 0.48}
            if kind in kinds:
                out.append(Drill(kind=kind, sub_goal=goal, puck=puck, seed=seed + 1000 * i + len(SHOT_KINDS) * i + k))
    return out


def shot_drill(drill: Drill, controller: Controller, *, table: Table, urdf: str | Path, plant: str = 'kinematic',
               timeout_s: float = 6.0, observer: Callable[[Snapshot], None] | None = None) -> RobotShot | None:
    """Take one drill's shot in the simulated cell; the shot as tallied (None if the controller never struck).

    The robot serves (the puck at rest in front of its goal), the puck is moved to the drill's place, the
    person's mallet rests in a corner at their end, out of the shots' way, and from 0.6 s on the controller is stepped at
    every camera frame from the true puck until it ends; the puck is then followed until the shot is settled (it
    reached the person's end, or was touched again) or for 2.5 s at most. ``observer`` is given the true scene at
    every camera frame from the puck put down until the drill ends.
    """
    cell = CellParams(person_plays=False, keep_contacts=True, rules=RulesParams(first_server=ROBOT))
    hockey = PLANTS[plant](table, urdf, seed=drill.seed, cell=cell)
    hockey.cell.physics.set_person_paddle_target(*hand_aside(table))
    events: list[GameEvent] = []
    contacts = hockey.cell.record.contacts
    placed = began = False
    ended_s: float | None = None
    judged = 0
    while hockey.time_s < timeout_s:
        happened, snapshot = hockey.step(until_s=timeout_s if ended_s is None else min(timeout_s, ended_s + 2.5))
        events.extend(happened)
        if placed and snapshot is not None and observer is not None:
            observer(snapshot)
        if any(e.kind is GameEventKind.SERVED for e in happened) and not placed:
            hockey.cell.physics.place_puck(*drill.puck)
            placed = True
        if any(e.kind in (GameEventKind.GOAL, GameEventKind.OFF_TABLE) for e in happened) or \
                (ended_s is not None and hockey.time_s > ended_s + 2.5):
            break
        if len(contacts) > judged and not hockey.cell.physics.touching:
            judged = len(contacts)
            if first_shot_settled(table, contacts, events):
                break  # the shot's crossing is known: the rest of the puck's way changes nothing
        if snapshot is None or snapshot.puck is None or hockey.time_s < 0.6 or ended_s is not None:
            continue
        px, py = hockey.paddle()
        p = snapshot.puck
        obs = Observation(stamp_ns=round(hockey.time_s * 1e9), puck_x=p.x, puck_y=p.y, puck_vx=p.vx, puck_vy=p.vy,
                          paddle_x=px, paddle_y=py)
        if not began:
            controller.begin(obs, drill.sub_goal)
            began = True
        command, result, _ = controller.step(obs)
        if isinstance(command, PaddleTrajectory):
            hockey.command(command.points)
        if result is not None:
            ended_s = hockey.time_s
    tally = tally_robot(table, hockey.cell.record.contacts, events,
                        kind_at=lambda _: (drill.kind, drill.sub_goal['target_y']))
    return tally.shots[0] if tally.shots else None


def drill_shots(agent: Agent, count: int, *, seed: int, table: Table, urdf: str | Path, plant: str,
                kinds: Collection[str] = SHOT_KINDS) -> list[RobotShot]:
    """The agent's shot controllers taking the same seeded drills; a shot that was never struck counts as one."""
    shots = []
    for drill in drills(count, seed=seed, kinds=kinds):
        shot = shot_drill(drill, agent.loop.controllers[drill.kind], table=table, urdf=urdf, plant=plant)
        shots.append(shot or RobotShot(time_s=0.0, kind=drill.kind, target_y=drill.sub_goal['target_y'], crossed_y=None,
                                       outcome='not struck', speed=0.0))
    return shots
