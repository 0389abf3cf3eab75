"""The robot's baseline: it blocks where an incoming puck crosses its line, guards between puck and goal, returns slow pucks."""

from __future__ import annotations

import math
from dataclasses import dataclass

import pytest

from lfo_primitives_ros.hockey.baseline import BaselineParams, BaselinePlayer
from lfo_primitives_ros.hockey.puck_model import PuckBelief, crossing


@dataclass(frozen=True)
class _Table:
    length: float = 1.948
    width: float = 1.038
    goal_width: float = 0.25
    puck_radius: float = 0.03165
    mallet_radius: float = 0.04815


def test_an_incoming_puck_is_met_where_it_crosses_the_defence_line() -> None:
    player = BaselinePlayer(_Table())
    puck = PuckBelief(0.5, 0.0, -2.0, -0.12)
    [point] = player.plan(puck, (-0.85, 0.0))
    assert player.mode == 'block'
    when, there = crossing(player.model, puck, player.params.defence_x)
    assert (point.x, point.y) == pytest.approx((player.params.defence_x, there.y))
    assert point.time_s <= when


def test_a_bank_shot_is_met_after_its_rim_and_the_paddle_never_leaves_the_goal_mouth() -> None:
    player = BaselinePlayer(_Table())
    [point] = player.plan(PuckBelief(0.5, 0.3, -2.0, 2.0), (-0.85, 0.0))
    assert player.mode == 'block'
    assert abs(point.y) <= player.params.cover
    [wide] = player.plan(PuckBelief(0.5, 0.0, -2.0, -0.9), (-0.85, 0.0))
    assert wide.y == -player.params.cover


def test_a_puck_on_the_far_half_is_guarded_between_it_and_the_goal() -> None:
    player = BaselinePlayer(_Table())
    [point] = player.plan(PuckBelief(0.5, 0.4, 0.0, 0.0), (-0.85, 0.0))
    assert player.mode == 'guard'
    # On the line from the goal's centre to the puck.
    goal_x = -0.974
    assert point.y / (point.x - goal_x) == pytest.approx(0.4 / (0.5 - goal_x))
    assert player.plan(None, None)[0].y == 0.0


def test_a_slow_puck_in_reach_is_set_behind_then_hit_towards_the_persons_goal() -> None:
    player = BaselinePlayer(_Table())
    puck = PuckBelief(-0.65, -0.1, 0.0, 0.0)
    [setup] = player.plan(puck, (-0.85, 0.2))
    assert player.mode == 'set'
    assert setup.x < puck.x and setup.vx == setup.vy == 0.0
    [strike] = player.plan(puck, (setup.x, setup.y))
    assert player.mode == 'strike'
    aim = (0.974 - puck.x, 0.0 - puck.y)
    assert math.atan2(strike.vy, strike.vx) == pytest.approx(math.atan2(aim[1], aim[0]))
    assert math.hypot(strike.vx, strike.vy) == pytest.approx(player.params.strike_speed)
    assert strike.x > puck.x  # through the puck


def test_a_fast_puck_in_reach_is_blocked_not_struck_and_nan_is_treated_as_unseen() -> None:
    player = BaselinePlayer(_Table())
    player.plan(PuckBelief(-0.65, 0.0, -1.5, 0.0), (-0.85, 0.0))
    assert player.mode == 'block'
    [point] = player.plan(PuckBelief(math.nan, 0.0, 0.0, 0.0), (-0.85, 0.0))
    assert player.mode == 'guard' and math.isfinite(point.x)


def test_a_defence_line_outside_the_robots_half_is_refused() -> None:
    with pytest.raises(ValueError, match='defence_x'):
        BaselinePlayer(_Table(), BaselineParams(defence_x=0.2))
