"""The hockey controllers on their own: what they command, where, and when they say a primitive has ended."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from lfo_msgs_py.values import OutcomeResult, PaddleTrajectory
from lfo_primitives_ros.hockey.arm_driver import ArmDriverParams, Workspace
from lfo_primitives_ros.hockey.controllers import ControllerParams, HockeyController, controller_maker
from lfo_primitives_ros.hockey.models import ExactModels, paddle_velocity_for, predict_path
from lfo_primitives_ros.hockey.puck_model import PuckBelief
from lfo_primitives_ros.hockey.table import Table, load_table
from lfo_primitives_ros.hockey.task import KINDS, Observation
from support.arm import kinematics, reachability

TABLE_FILE = Path(__file__).resolve().parents[3] / 'config' / 'hockey' / 'table.yaml'
GOALS = {
    'straight_shot': {'target_y': 0.03, 'speed': 1.8},
    'bank_shot': {'target_y': -0.02, 'rim_x': 0.1, 'rim_y': 0.487, 'speed': 1.8},
    'defend_goal': {'x': -0.85, 'y': 0.0},
    'slow_puck': {'vx': 0.8, 'vy': 0.1},
    'idle': {'x': -0.84, 'y': -0.05},
}


@pytest.fixture(scope='module')
def table() -> Table:
    return load_table(TABLE_FILE)


@pytest.fixture(scope='module')
def reach() -> Workspace:
    return Workspace(ArmDriverParams(), kinematics(), reachability())


def controller(kind: str, table: Table, reach: Workspace) -> HockeyController:
    return HockeyController(kind, table, ExactModels(table), reach, ControllerParams())


def obs(t: float, puck: tuple[float, float, float, float], paddle: tuple[float, float] = (-0.8, -0.05)) -> Observation:
    return Observation(round(t * 1e9), *puck, *paddle)


def test_nothing_is_commanded_outside_the_arms_reach(table: Table, reach: Workspace) -> None:
    """Pucks anywhere, at rest or flying, every kind: every point of every command is one the driver need not move."""
    rng = np.random.default_rng(3)
    commanded = 0
    for kind in KINDS:
        for _ in range(12):
            puck = (rng.uniform(-0.9, 0.9), rng.uniform(-0.45, 0.45), rng.uniform(-3, 3), rng.uniform(-2, 2))
            paddle = reach.clamp(rng.uniform(-0.9, -0.55), rng.uniform(-0.45, 0.3))[:2]
            c = controller(kind, table, reach)
            c.begin(obs(0.0, puck, paddle), GOALS[kind])
            for i in range(6):
                state = PuckBelief(*puck)
                ahead = predict_path(ExactModels(table), state, table=table, horizon_s=0.1).at(i / 60) or state
                command, _, _ = c.step(obs(i / 60, (ahead.x, ahead.y, ahead.vx, ahead.vy), paddle))
                if isinstance(command, PaddleTrajectory):
                    for point in command.points:
                        assert not reach.clamp(point.x, point.y)[2], (kind, puck, point)
                        assert all(math.isfinite(v) for v in (point.x, point.y, point.vx, point.vy))
                        commanded += 1
    assert commanded > 100


def test_a_shot_at_a_puck_at_rest_sets_behind_it_on_the_line_to_its_target(table: Table, reach: Workspace) -> None:
    c = controller('straight_shot', table, reach)
    puck = (-0.66, -0.02, 0.0, 0.0)
    c.begin(obs(0.0, puck), {'target_y': 0.03, 'speed': 1.4})  # a speed the arm's strike gives from there
    command, result, _ = c.step(obs(0.0, puck))
    assert result is None and isinstance(command, PaddleTrajectory)
    setup, contact = command.points[0], command.points[1]
    target = (table.length / 2, GOALS['straight_shot']['target_y'])
    # Set point, contact and the puck on one line towards the target (the shot leaves along the line of centres).
    to_target = math.atan2(target[1] - puck[1], target[0] - puck[0])
    assert math.atan2(puck[1] - setup.y, puck[0] - setup.x) == pytest.approx(to_target, abs=0.01)
    assert math.hypot(puck[0] - contact.x, puck[1] - contact.y) == pytest.approx(table.puck_radius + table.mallet_radius,
                                                                              abs=1e-3)
    # Through the puck at the speed the impact model asks to send it off at 1.4 m/s (about 1.4 / (1 + e) for a
    # puck at rest, a little more for the paddle's recoil): the model inverted, not a constant of the controller.
    wanted = (1.4 * math.cos(to_target), 1.4 * math.sin(to_target))
    strike = paddle_velocity_for(ExactModels(table), puck_velocity=(0.0, 0.0), wanted_out=wanted)
    assert math.hypot(contact.vx, contact.vy) == pytest.approx(math.hypot(*strike.paddle_velocity), rel=0.01)
    assert 1.4 / (1 + table.mallet_restitution) < math.hypot(contact.vx, contact.vy) < 1.4 / table.mallet_restitution
    assert setup.vx == setup.vy == 0.0 and contact.time_s > setup.time_s


def test_models_that_learn_are_taken_up_as_a_primitive_begins_never_during_a_strike(table: Table, reach: Workspace) -> None:
    """A paddle that recoils less needs a slower strike for the same shot: the strike planned goes on at the speed
    of the models it began with, the next one is planned with the newest."""
    newest = [ExactModels(table)]
    c = controller_maker(table, newest[0], reach, follow=lambda: newest[0])('straight_shot', {})
    puck = (-0.66, -0.02, 0.0, 0.0)
    goal = {'target_y': 0.03, 'speed': 1.4}

    def strike_speed(t: float) -> float:
        command, result, _ = c.step(obs(t, puck))
        assert result is None and isinstance(command, PaddleTrajectory)
        return math.hypot(command.points[1].vx, command.points[1].vy)

    began_with = newest[0]
    c.begin(obs(0.0, puck), goal)
    planned = strike_speed(0.0)
    newest[0] = ExactModels(table, recoil=0.0)  # relearnt meanwhile
    assert strike_speed(1 / 60) == pytest.approx(planned, rel=1e-6) and c.models is began_with
    assert c.describe() == {'models': 'exact'}
    c.begin(obs(0.5, puck), goal)
    assert strike_speed(0.5) < planned * 0.99


def test_defend_stands_where_the_incoming_puck_will_cross_its_line(table: Table, reach: Workspace) -> None:
    c = controller('defend_goal', table, reach)
    puck = (0.2, 0.05, -2.0, -0.25)
    c.begin(obs(0.0, puck), GOALS['defend_goal'])
    command, result, _ = c.step(obs(0.0, puck))
    assert result is None and isinstance(command, PaddleTrajectory)
    crossing = predict_path(ExactModels(table), PuckBelief(*puck), table=table, horizon_s=2.0, until_x=-0.85).crossing(-0.85)
    assert crossing is not None
    end = command.points[-1]
    assert (end.x, end.y) == pytest.approx((-0.85, crossing.y), abs=0.01)


def test_defend_fails_when_the_puck_gets_past_and_completes_when_it_turns_away(table: Table, reach: Workspace) -> None:
    c = controller('defend_goal', table, reach)
    c.begin(obs(0.0, (-0.5, 0.0, -2.0, 0.0)), GOALS['defend_goal'])
    c.step(obs(0.0, (-0.5, 0.0, -2.0, 0.0)))
    _, result, detail = c.step(obs(0.2, (-0.95, 0.0, -2.0, 0.0), paddle=(-0.85, 0.2)))
    assert result is OutcomeResult.FAILED, detail
    c.begin(obs(1.0, (-0.5, 0.0, -2.0, 0.0)), GOALS['defend_goal'])
    c.step(obs(1.0, (-0.5, 0.0, -2.0, 0.0)))
    _, result, detail = c.step(obs(1.1, (-0.6, 0.0, 0.5, 0.0), paddle=(-0.85, 0.0)))
    assert result is OutcomeResult.COMPLETED, detail


def test_idle_rests_at_its_sub_goal_until_the_puck_comes_over(table: Table, reach: Workspace) -> None:
    c = controller('idle', table, reach)
    c.begin(obs(0.0, (0.5, 0.0, 0.3, 0.0)), GOALS['idle'])
    command, result, _ = c.step(obs(0.0, (0.5, 0.0, 0.3, 0.0)))
    assert result is None and isinstance(command, PaddleTrajectory)
    assert (command.points[-1].x, command.points[-1].y) == pytest.approx((-0.84, -0.05), abs=1e-6)
    _, result, _ = c.step(obs(0.4, (-0.05, 0.0, 1.0, 0.0)))
    assert result is None  # on the robot's half but going away: still resting
    _, result, _ = c.step(obs(0.5, (-0.05, 0.0, -1.0, 0.0)))
    assert result is OutcomeResult.COMPLETED


def test_a_puck_out_of_reach_fails_a_shot_within_its_patience(table: Table, reach: Workspace) -> None:
    c = controller('straight_shot', table, reach)
    far = (0.6, 0.0, 0.0, 0.0)  # at rest on the person's half: never in reach
    c.begin(obs(0.0, far), GOALS['straight_shot'])
    results = [c.step(obs(i / 60, far))[1:] for i in range(60)]
    failed = [i for i, (result, _) in enumerate(results) if result is OutcomeResult.FAILED]
    assert failed and failed[0] / 60 <= ControllerParams().patience_s + 0.05, results[-1]
    assert 'cannot be reached' in results[failed[0]][1]


def test_an_unseen_puck_ends_a_shot_and_a_bad_sub_goal_is_refused(table: Table, reach: Workspace) -> None:
    c = controller('bank_shot', table, reach)
    with pytest.raises(ValueError, match='rim_x'):
        c.begin(obs(0.0, (-0.66, 0.0, 0.0, 0.0)), {'target_y': 0.0, 'speed': 1.0})
    with pytest.raises(ValueError, match='not finite'):
        c.begin(obs(0.0, (-0.66, 0.0, 0.0, 0.0)), GOALS['bank_shot'] | {'speed': math.nan})
    c.begin(obs(0.0, (-0.66, 0.0, 0.0, 0.0)), GOALS['bank_shot'])
    gone = (math.nan, math.nan, math.nan, math.nan)
    assert c.step(obs(0.1, gone))[1] is None
    assert c.step(obs(0.7, gone))[1] is OutcomeResult.FAILED
    with pytest.raises(ValueError, match='not a hockey primitive'):
        controller('guide', table, reach)


def test_on_its_way_to_the_set_point_the_paddle_goes_round_the_puck(table: Table, reach: Workspace) -> None:
    c = controller('straight_shot', table, reach)
    puck, paddle = (-0.70, -0.05, 0.0, 0.0), (-0.61, -0.05)  # the paddle in front of the puck, the set point behind it
    c.begin(obs(0.0, puck, paddle), {'target_y': 0.0, 'speed': 1.4})
    command, _, _ = c.step(obs(0.0, puck, paddle))
    assert isinstance(command, PaddleTrajectory)
    first, setup = command.points[0], command.points[1]
    clear = table.puck_radius + table.mallet_radius + ControllerParams().pass_clearance_m
    assert math.hypot(first.x - puck[0], first.y - puck[1]) >= clear
    assert setup.x < puck[0] - table.puck_radius - table.mallet_radius  # then behind it
