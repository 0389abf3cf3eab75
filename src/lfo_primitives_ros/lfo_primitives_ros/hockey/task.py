"""The air hockey task as the framework sees it: its primitives, its selection state, its sub-goals, its symmetry.

Everything the generic framework (database, selection, controller gating, environment models) must
not know about pucks lives here: the paper's five primitive kinds, the state ``(Px, Py, dPx, dPy,
Hx, Hy)`` a decision is made in (the puck's position and velocity, the player's own paddle), each
kind's sub-goal keys, and what the environment models learned from observed impacts take and give.

The robot's side: the agent plays from the table's -x end, and every state and sub-goal in the
primitive database is as the robot would see it. The person plays from the +x end, so their
instances are brought to the robot's side by the table's symmetry, a half turn about the table's
centre (:func:`to_robot_side`): ``(x, y) -> (-x, -y)`` for positions and velocities alike. A half turn,
not a mirror: it keeps the player's left on their left, so a person's bank shot off the rim on
their left is the robot's bank shot off the rim on its left, and the physics (spin, the turn a rim
gives the puck) is the same after it.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

__all__ = [
    'KINDS',
    'MODELS',
    'PLAYERS',
    'SHOT_KINDS',
    'STATE_NAMES',
    'SUB_GOAL_KEYS',
    'ModelSpec',
    'Observation',
    'sub_goal_to_robot_side',
    'to_robot_side',
]

KINDS: tuple[str, ...] = ('straight_shot', 'bank_shot', 'defend_goal', 'slow_puck', 'idle')
"""The paper's primitives: a shot straight at the goal, a shot off a side rim, defending the goal,
hitting a slow puck in reach, resting while the puck is on the opponent's half."""
SHOT_KINDS: tuple[str, ...] = ('straight_shot', 'bank_shot')
PLAYERS: tuple[str, ...] = ('robot', 'person')
"""The robot plays from the -x end, the person from the +x end (the simulator's rules use the same names)."""

STATE_NAMES: tuple[str, ...] = ('Px', 'Py', 'dPx', 'dPy', 'Hx', 'Hy')
"""Puck position (m) and velocity (m/s), and the player's own paddle position (m), on the robot's side."""

SUB_GOAL_KEYS: dict[str, tuple[str, ...]] = {
    # Where the puck crossed the opponent's goal line (y, m) and its speed as it left the paddle (m/s).
    'straight_shot': ('target_y', 'speed'),
    # The same, and where the puck hit the side rim on its way (m).
    'bank_shot': ('target_y', 'rim_x', 'rim_y', 'speed'),
    # Where the paddle met (or stood to meet) the puck coming at the goal (m).
    'defend_goal': ('x', 'y'),
    # The puck's velocity as it left the paddle (m/s).
    'slow_puck': ('vx', 'vy'),
    # Where the paddle rested (m).
    'idle': ('x', 'y'),
}
"""Each kind's sub-goal: the outcome its instance reached, in table coordinates on the robot's side."""

_SPATIAL_KEYS = frozenset({'target_y', 'rim_x', 'rim_y', 'x', 'y', 'vx', 'vy'})
"""Sub-goal keys that are coordinates of the table frame (the half turn negates them); the rest are scalars."""


@dataclass(frozen=True, kw_only=True)
class ModelSpec:
    """What one environment model learns from observed impacts: its inputs and outputs, by name."""

    name: str
    inputs: tuple[str, ...]
    outputs: tuple[str, ...]


MODELS: dict[str, ModelSpec] = {spec.name: spec for spec in (
    # A paddle hitting the puck, in the contact's frame at the moment of impact: n the unit vector from
    # the paddle's centre to the puck's, t = n turned +90 degrees about z. In: the puck's velocity just
    # before and the paddle's; out: the puck's velocity just after, in the same frame (m/s).
    ModelSpec(name='paddle_impact', inputs=('vn_in', 'vt_in', 'paddle_vn', 'paddle_vt'), outputs=('vn_out', 'vt_out')),
    # A side rim: the puck's speed (m/s) and its angle to the rim (rad, 0 grazing, pi/2 head-on), before and after.
    ModelSpec(name='rim_impact', inputs=('speed_in', 'angle_in'), outputs=('speed_out', 'angle_out')),
    # Sliding free between impacts: how fast the puck slows (m/s^2) at a speed (m/s).
    ModelSpec(name='free_motion', inputs=('speed',), outputs=('deceleration',)),
)}
"""The environment models action generation uses (paper, section 5.1), keyed by the name samples are stored under."""


@dataclass(frozen=True, slots=True)
class Observation:
    """One camera frame of the task from one player's side: the puck (m, m/s) and the player's own paddle (m).

    A puck that is not in view (hidden by the arm, out of play) has NaN coordinates: ``puck_seen`` is
    False, and the state is then not one a decision can be made in.
    """

    stamp_ns: int
    puck_x: float
    puck_y: float
    puck_vx: float
    puck_vy: float
    paddle_x: float
    paddle_y: float

    @property
    def state(self) -> tuple[float, float, float, float, float, float]:
        """The selection state ``(Px, Py, dPx, dPy, Hx, Hy)``."""
        return (self.puck_x, self.puck_y, self.puck_vx, self.puck_vy, self.paddle_x, self.paddle_y)

    @property
    def puck_seen(self) -> bool:
        return math.isfinite(self.puck_x) and math.isfinite(self.puck_y)

    @property
    def puck_speed(self) -> float:
        return math.hypot(self.puck_vx, self.puck_vy)


def to_robot_side(observation: Observation) -> Observation:
    """The person's observation as the robot would see the same play from its end: the half turn."""
    return Observation(stamp_ns=observation.stamp_ns, puck_x=-observation.puck_x, puck_y=-observation.puck_y,
                       puck_vx=-observation.puck_vx, puck_vy=-observation.puck_vy,
                       paddle_x=-observation.paddle_x, paddle_y=-observation.paddle_y)


def sub_goal_to_robot_side(sub_goal: Mapping[str, float]) -> dict[str, float]:
    """A sub-goal of the person's as the robot's: table coordinates turned, speeds kept."""
    return {key: -value if key in _SPATIAL_KEYS else value for key, value in sub_goal.items()}
