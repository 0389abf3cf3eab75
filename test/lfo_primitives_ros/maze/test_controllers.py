"""The maze's action controllers: the observation-only agent plays, and no command exceeds the limit."""

from __future__ import annotations

import collections
import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from lfo_msgs_py.values import GameEventKind, OutcomeResult
from lfo_primitives_ros.framework.executive import Executive, ExecutiveParams
from lfo_primitives_ros.framework.selection import SelectionParams, Selector
from lfo_primitives_ros.framework.stepping import AgentLoop
from lfo_primitives_ros.maze.controllers import ControllerParams, PrimitiveController
from lfo_primitives_ros.maze.task import KINDS, SUB_GOAL_KEYS, ContactParams, Observation, acceleration_of
from lfo_sim_bridge.maze.play import maze_agent, play_agent
from support.primitives import LAYOUT, observed_points, points
from support.ros_graph import REPO_ROOT

PARAMS = ControllerParams()


def test_the_observation_only_agent_completes_games_without_falling() -> None:
    agent = maze_agent(observed_points(), LAYOUT, REPO_ROOT / 'config' / 'maze' / 'agent.yaml')
    assert agent.executive.params.time_limits_s['roll_to_corner'] == 15.0  # the file's values, not defaults
    for seed in range(3):
        game = play_agent(LAYOUT, agent.loop, seed=seed)
        kinds = collections.Counter(e.kind for e in game.events)
        assert game.events[-1].kind is GameEventKind.GOAL, game.events[-1]
        assert kinds[GameEventKind.FELL] == 0 and kinds[GameEventKind.STUCK] == 0
        assert game.duration_s < 40.0
        assert {p.decision.kind for p in game.primitives} == set(KINDS)
        assert game.max_command <= PARAMS.max_tilt


def _observation(values: tuple[float, float, float, float]) -> Observation:
    return Observation(0, *values, 0.0, 0.0)


finite = st.floats(min_value=-1e3, max_value=1e3, allow_nan=False)
sub_goals = st.fixed_dictionaries({k: finite for k in ('x', 'y', 'vx', 'vy', 'bx', 'by', 'via_x', 'via_y')})


@settings(max_examples=300, deadline=None)
@given(kind=st.sampled_from(KINDS), goal=sub_goals,
       start=st.tuples(st.floats(-0.13, 0.13), st.floats(-0.11, 0.11), finite, finite),
       later=st.tuples(st.floats(-0.13, 0.13), st.floats(-0.11, 0.11), finite, finite))
def test_no_sub_goal_or_state_makes_a_controller_exceed_its_tilt_limit(kind, goal, start, later) -> None:
    controller = PrimitiveController(kind, LAYOUT, PARAMS, ContactParams())
    controller.begin(_observation(start), goal)
    for values in (start, later):
        command, _, _ = controller.step(_observation(values))
        assert math.isfinite(command.x) and math.isfinite(command.y)
        assert abs(command.x) <= PARAMS.max_tilt + 1e-12 and abs(command.y) <= PARAMS.max_tilt + 1e-12


@settings(max_examples=200, deadline=None)
@given(kind=st.sampled_from(KINDS), data=st.data())
def test_a_sub_goal_with_a_missing_or_non_finite_value_is_refused(kind, data) -> None:
    needed = sorted(SUB_GOAL_KEYS[kind])
    goal = {key: 0.01 for key in needed}
    key = data.draw(st.sampled_from(needed))
    broken = data.draw(st.sampled_from(['missing', math.nan, math.inf]))
    if broken == 'missing':
        del goal[key]
    else:
        goal[key] = broken
    controller = PrimitiveController(kind, LAYOUT, PARAMS, ContactParams())
    with pytest.raises(ValueError, match=kind):
        controller.begin(Observation(0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0), goal)


def test_a_roll_to_corner_that_leaves_its_wall_along_the_way_has_failed() -> None:
    controller = PrimitiveController('roll_to_corner', LAYOUT, PARAMS, ContactParams())
    y_on_wall = 0.1095 - LAYOUT.marble_radius  # touching the top wall
    controller.begin(Observation(0, 0.0, y_on_wall, 0.04, 0.0, 0.0, 0.0), {'x': 0.1256, 'y': 0.1031, 'bx': 0.0, 'by': 0.0})
    result = None
    for i in range(1, 60):  # drifts down, away from the wall, for a second
        result = result or controller.step(Observation(i * 16_666_667, 0.0, y_on_wall - 0.0005 * i, 0.04, -0.03,
                                                        0.0, 0.0))[1]
    assert result is OutcomeResult.FAILED


def _sitting_in_a_corner_loop(at_once_s: float) -> AgentLoop:
    """The issue's case: the marble at rest in the top right corner, and the nearest point a roll_to_corner whose
    corner is that one (its controller reports the capture after the dwell), a leave_corner point a little farther."""
    data = points([(0.1250, 0.1031, 0.0, 0.0, 0.0, 0.0), (0.1256, 0.0990, 0.0, 0.0, 0.0, 0.0)],
                  ['roll_to_corner', 'leave_corner'],
                  [{'x': 0.1256, 'y': 0.1031, 'bx': 0.0, 'by': 0.01}, {'bx': 0.01, 'by': 0.0, 'vx': 0.0, 'vy': -0.05}])
    selector = Selector(data, SelectionParams(weights=(1.0, 1.0, 0.25, 0.25, 1.0, 1.0), n=1))
    controllers = {kind: PrimitiveController(kind, LAYOUT, PARAMS, ContactParams()) for kind in KINDS}
    return AgentLoop(Executive(selector, ExecutiveParams(at_once_s=at_once_s)), controllers)


@pytest.mark.parametrize('at_once_s', [0.0, ExecutiveParams().at_once_s], ids=['without', 'with'])
def test_a_roll_to_the_corner_the_marble_sits_in_is_not_chosen_again_and_again(at_once_s: float) -> None:
    loop = _sitting_in_a_corner_loop(at_once_s)
    corner = (0.1256, 0.1095 - LAYOUT.marble_radius)
    for frame in range(60):  # a second of the marble at rest in the corner (a controller ending at once moves nothing)
        loop.step(Observation(frame * 16_666_667, *corner, 0.0, 0.0, 0.0, 0.0))
    kinds = [p.decision.kind for p in loop.primitives]
    assert loop.primitives[0].detail == 'captured' and loop.primitives[0].result is OutcomeResult.COMPLETED
    if at_once_s == 0.0:  # counted by time alone, nothing ends at once: the same choice, every capture dwell
        assert kinds == ['roll_to_corner'] * len(kinds) and len(kinds) >= 5
    else:
        assert kinds == ['roll_to_corner', 'leave_corner']


def test_a_roll_along_a_wall_begun_out_in_the_lane_presses_back_towards_its_wall() -> None:
    """A marble knocked 15 mm off the lower inner wall (or a roll off it chosen there) goes back to the wall its
    sub-goal's end lies on, rather than roll on free into the middle lane's holes (20 mm above it)."""
    wall_top = -0.035 + LAYOUT.marble_radius
    controller = PrimitiveController('roll_off_wall', LAYOUT, PARAMS, ContactParams())
    off_wall = Observation(0, 0.05, wall_top + 0.015, -0.03, 0.0, 0.0, 0.0)
    controller.begin(off_wall, {'x': -0.083, 'y': -0.034, 'vx': -0.024, 'vy': -0.024, 'bx': 0.006, 'by': 0.016})
    command, result, _ = controller.step(off_wall)
    assert result is None
    _, ay = acceleration_of(command.x, command.y)
    assert ay <= -PARAMS.press  # at least the press towards the wall below it


def _lateral(kind: str, x: float, y: float, vx: float, params: ControllerParams) -> float:
    """The acceleration across a roll along x (m/s^2, up positive) that a controller asks for, heading on at vx."""
    controller = PrimitiveController(kind, LAYOUT, params, ContactParams())
    obs = Observation(0, x, y, vx, 0.0, 0.0, 0.0)
    end = x + math.copysign(0.05, vx)
    controller.begin(obs, {'x': end, 'y': y, 'vx': vx, 'vy': 0.0, 'via_x': (x + end) / 2, 'via_y': y, 'bx': 0.0, 'by': 0.0})
    command, result, _ = controller.step(obs)
    assert result is None
    return acceleration_of(command.x, command.y)[1]


@pytest.mark.parametrize('kind', ['guide', 'roll_from_wall'])
def test_a_roll_heading_over_a_hole_is_steered_clear_of_it_and_one_passing_wide_is_not(kind: str) -> None:
    """The middle lane's hole at (0.020, 0.002): rolling at it 1 mm above its centre, or 18 mm (its edge 10.5 mm
    from the marble's centre: nearer than a marble at full speed can turn), the marble is pushed up, away from the
    centre; 25 mm above it, the command is what it would be on a board without holes."""
    def lateral(y: float, params: ControllerParams) -> float:
        return _lateral(kind, 0.005, y, 0.05, params)

    blind = ControllerParams(hole_push=0.0)
    assert lateral(0.003, PARAMS) - lateral(0.003, blind) >= 0.5 * PARAMS.hole_push
    assert lateral(0.020, PARAMS) > lateral(0.020, blind)
    assert lateral(0.027, PARAMS) == lateral(0.027, blind)


def test_a_marble_at_rest_beside_a_hole_or_rolling_away_from_it_is_not_pushed_off_it() -> None:
    """10 mm above the middle lane's hole at (0.020, 0.002), inside its margin: only a roll closing in on it is steered."""
    def lateral(x: float, vx: float, params: ControllerParams) -> float:
        return _lateral('guide', x, 0.012, vx, params)

    blind = ControllerParams(hole_push=0.0)
    for x, vx in ((0.020, 0.0), (0.025, 0.03), (0.015, -0.03)):  # at rest over it; past it, rolling away
        assert lateral(x, vx, PARAMS) == lateral(x, vx, blind)
    assert lateral(0.010, 0.03, PARAMS) > lateral(0.010, 0.03, blind)  # closing in on it: pushed up, away from it
