"""The rules of play: serve, goals on both sides, the puck off the table, 15 s on one side."""

from __future__ import annotations

from lfo_msgs_py.values import GameEventKind
from lfo_primitives_ros.hockey.table import PhysicsNoise, load_table
from lfo_sim_bridge.hockey.physics import HockeyPhysics, PuckState
from lfo_sim_bridge.hockey.rules import PERSON, ROBOT, HockeyRules, RulesParams
from support.ros_graph import REPO_ROOT

TABLE = load_table(REPO_ROOT / 'config' / 'hockey' / 'table.yaml')


def _at(x: float, y: float) -> PuckState:
    return PuckState(x, y, 0.0, 0.0, 0.0)


def _kinds(events) -> list[GameEventKind]:
    return [event.kind for event in events]


def test_a_shot_into_the_robots_goal_scores_for_the_person_and_the_robot_serves() -> None:
    """Played on the physics: the puck driven straight into the robot's goal."""
    physics = HockeyPhysics(TABLE, urdf=None, noise=PhysicsNoise())
    rules = HockeyRules(TABLE)
    events = rules.update(physics.time_s, physics.puck())
    assert _kinds(events) == [GameEventKind.STARTED, GameEventKind.SERVED]
    assert (events[1].x, events[1].y) == rules.serve_point(PERSON)
    physics.place_puck(events[1].x, events[1].y, -3.0, 0.1)
    goals = []
    for _ in range(1000):
        physics.step(0.002)
        goals += [e for e in rules.update(physics.time_s, physics.puck()) if e.kind is GameEventKind.GOAL]
        if goals:
            break
    assert len(goals) == 1 and goals[0].x < TABLE.robot_goal_x and 'person scored' in goals[0].detail
    assert rules.score == {ROBOT: 0, PERSON: 1}
    later = rules.update(physics.time_s + 1.0, physics.puck())
    assert _kinds(later) == [GameEventKind.SERVED] and (later[0].x, later[0].y) == rules.serve_point(ROBOT)
    assert rules.serve_point(ROBOT)[0] < 0 < rules.serve_point(PERSON)[0]


def test_a_puck_into_the_persons_goal_scores_for_the_robot() -> None:
    rules = HockeyRules(TABLE, RulesParams(first_server=ROBOT))
    rules.update(0.0, _at(0, 0))
    assert _kinds(rules.update(0.5, _at(0.98, 0.05))) == [GameEventKind.GOAL]
    assert rules.score == {ROBOT: 1, PERSON: 0}
    assert not rules.in_play and _kinds(rules.update(0.7, _at(2.0, 0.0))) == []  # out of play: nothing more judged


def test_a_puck_beyond_an_end_rim_outside_the_goal_is_off_the_table() -> None:
    rules = HockeyRules(TABLE)
    rules.update(0.0, _at(0, 0))
    events = rules.update(0.1, _at(-0.99, 0.3))
    assert _kinds(events) == [GameEventKind.OFF_TABLE] and rules.score == {ROBOT: 0, PERSON: 0}
    assert _kinds(rules.update(1.1, _at(-0.99, 0.3))) == [GameEventKind.SERVED]


def test_a_puck_kept_on_one_side_for_more_than_15_s_is_served_by_the_other_side() -> None:
    rules = HockeyRules(TABLE)
    rules.update(0.0, _at(0, 0))  # the person serves: the puck starts on the person's half
    times = [k * 0.5 for k in range(1, 60)]
    stuck = []
    for t in times:
        x = 0.4 if t < 5 else -0.3  # crosses to the robot's half at 5 s, then rests there
        events = rules.update(t, _at(x, 0.2))
        stuck += [(t, e) for e in events if e.kind is GameEventKind.STUCK]
        if stuck:
            assert _kinds(events) == [GameEventKind.STUCK]
            break
    t, event = stuck[0]
    assert 20.0 < t <= 20.5 and 'robot' in event.detail
    served = rules.update(t + 1.0, _at(-0.3, 0.2))
    assert _kinds(served) == [GameEventKind.SERVED] and served[0].x > 0  # the person serves


def test_a_game_played_to_time_ends_with_the_final_score() -> None:
    rules = HockeyRules(TABLE, RulesParams(first_server=ROBOT))
    rules.update(0.0, _at(0, 0))
    rules.update(0.5, _at(0.98, 0.05))
    final = rules.end(60.0)
    assert final.kind is GameEventKind.ENDED and final.stamp_ns == 60 * 10**9
    assert final.detail == 'full time: robot 1 - person 0'


def test_in_drills_nobody_serves_the_puck_is_in_play_from_each_put_until_it_goes_out() -> None:
    rules = HockeyRules(TABLE, RulesParams(serves=False))
    assert _kinds(rules.update(0.0, _at(0.0, 0.0))) == [GameEventKind.STARTED]
    assert rules.update(30.0, _at(0.0, 0.0)) == [] and not rules.in_play  # no serve, however long
    put = rules.put(31.0, -0.7, -0.1)
    assert _kinds(put) == [GameEventKind.SERVED] and (put[0].x, put[0].y) == (-0.7, -0.1) and rules.in_play
    goal = rules.update(32.0, _at(TABLE.length / 2 + 0.01, 0.0))
    assert _kinds(goal) == [GameEventKind.GOAL] and rules.score == {ROBOT: 1, PERSON: 0}
    assert goal[0].detail.endswith('off the table until put down again')
    assert rules.update(40.0, _at(0.0, 0.0)) == [] and not rules.in_play  # out of play until the next put
    assert _kinds(rules.put(41.0, -0.65, 0.0)) == [GameEventKind.SERVED] and rules.in_play

def test_the_rules_are_quiet_only_where_no_puck_near_this_one_could_make_an_event_or_change_side() -> None:
    rules = HockeyRules(TABLE, RulesParams(first_server=ROBOT))
    assert not rules.quiet(_at(-0.5, 0.0), 0.01, 0.1)  # before the serve
    rules.update(0.0, _at(-0.5, 0.0))
    rules.update(0.002, _at(-0.5, 0.0))
    assert rules.quiet(_at(-0.5, 0.0), 0.05, 1.0)
    assert not rules.quiet(_at(-0.03, 0.0), 0.05, 1.0)  # it could cross the centre line
    assert not rules.quiet(_at(-TABLE.length / 2 + 0.03, 0.0), 0.05, 1.0)  # or the goal line
    assert not rules.quiet(_at(-0.5, TABLE.width / 2 - 0.02), 0.05, 1.0)  # or the rim's
    assert not rules.quiet(_at(-0.5, 0.0), 0.05, 15.1)  # or be stuck on the robot's half by then
    assert not rules.quiet(_at(0.5, 0.0), 0.05, 1.0)  # the rules have it on the robot's half: a change of side
