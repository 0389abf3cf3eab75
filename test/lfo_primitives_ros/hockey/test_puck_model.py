"""A player's puck model: straight runs slow by the damping, rims reflect it, bank aims come off the rim into the goal."""

from __future__ import annotations

import math

import pytest

from lfo_primitives_ros.hockey.puck_model import PuckBelief, PuckModel, bank_direction, crossing

MODEL = PuckModel(half_width=0.519 - 0.03165, damping=0.25)


def test_a_straight_run_slows_by_the_damping() -> None:
    ahead = MODEL.predict(PuckBelief(0.0, 0.0, 2.0, 0.0), 1.0)
    assert ahead.vx == pytest.approx(2.0 * math.exp(-0.25))
    assert ahead.x == pytest.approx(2.0 * (1 - math.exp(-0.25)) / 0.25)
    assert ahead.y == 0.0


def test_the_rim_mirrors_the_puck_and_takes_its_share_of_each_component() -> None:
    frictionless = PuckModel(half_width=0.5, damping=0.0, restitution_normal=0.8, restitution_tangential=0.84)
    # 0.5 m to the rim at 1 m/s across: it meets the rim at t = 0.5 s, then comes back at 0.8 m/s.
    ahead = frictionless.predict(PuckBelief(0.0, 0.0, 1.0, 1.0), 1.0)
    assert (ahead.vx, ahead.vy) == pytest.approx((0.84, -0.8))
    assert (ahead.x, ahead.y) == pytest.approx((0.5 + 0.5 * 0.84, 0.5 - 0.5 * 0.8))


def test_a_bank_aim_reaches_its_target_after_the_rim() -> None:
    for side in (1, -1):
        for start in ((0.5, 0.0), (0.3, 0.3), (0.6, -0.2)):
            target = (-0.974, 0.05)
            ux, uy = bank_direction(MODEL, start, target, side)
            puck = PuckBelief(start[0], start[1], 3.0 * ux, 3.0 * uy)
            arrival = crossing(MODEL, puck, target[0], horizon_s=3.0, step_s=0.0005)
            assert arrival is not None
            assert arrival[1].y == pytest.approx(target[1], abs=0.01), (side, start)
            assert arrival[1].vy * side < 0  # it came off the rim it was aimed at


def test_no_crossing_for_a_puck_going_the_other_way_or_stopping_short() -> None:
    assert crossing(MODEL, PuckBelief(0.0, 0.0, 1.0, 0.0), -0.8) is None
    assert crossing(MODEL, PuckBelief(0.0, 0.0, -0.1, 0.0), -0.8) is None
