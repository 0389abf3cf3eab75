"""Learning from practice: choosing by value, crediting outcomes, and lessons that survive."""

from __future__ import annotations

import math
import random
from pathlib import Path

import pytest

from lfo_msgs_py.values import ActivePrimitive, GameEvent, GameEventKind, PrimitiveInstance
from lfo_primitives_ros.framework.database import PrimitiveDatabase
from lfo_primitives_ros.framework.practice import (
    ExperienceTracker,
    Learner,
    LearningParams,
    PracticeParams,
    ValueSelector,
)
from lfo_primitives_ros.framework.selection import SelectionError, SelectionParams
from support.primitives import points

PARAMS = SelectionParams(weights=(1.0, 1.0), alpha=1.0)


def selector(states, kinds, goals, values, **practice: float) -> ValueSelector:
    return ValueSelector(points(states, kinds, goals, values), PARAMS, PracticeParams(**practice))


def test_the_cheapest_nearby_action_is_chosen_and_distance_is_priced() -> None:
    choice = selector([(0.0, 0.0), (0.01, 0.0), (1.0, 0.0)], ['guide', 'roll_off_wall', 'leave_corner'],
                      [{'x': 1.0}, {'x': 2.0}, {'x': 3.0}], [10.0, 5.0, 0.0], distance_cost_s=100.0)
    decision = choice.decide((0.0, 0.0))
    assert decision.kind == 'roll_off_wall'  # 5 s + 1 s of distance beats 10 s; 0 s + 100 s does not
    assert decision.expected_cost_s == pytest.approx(6.0)  # V(s): the lowest Q + lambda d
    assert decision.neighbours == (101,) and decision.weights == (1.0,)
    assert choice.decide((0.9, 0.0)).kind == 'leave_corner'  # near it, the cheap far point wins


def test_sub_goals_weigh_cheaper_candidates_more() -> None:
    choice = selector([(0.0, 0.0), (0.0, 0.0)], ['guide', 'guide'], [{'x': 0.0}, {'x': 1.0}], [11.0, 10.0],
                      value_temperature_s=1.0)
    decision = choice.decide((0.0, 0.0))
    share = 1.0 / (1.0 + math.exp(-1.0))  # the cheaper point counts e times more
    assert decision.sub_goal['x'] == pytest.approx(share)
    assert decision.neighbours[decision.weights.index(1.0)] == 101


def test_only_the_n_candidates_that_count_most_make_the_sub_goal() -> None:
    choice = ValueSelector(points([(0.0, 0.0), (0.0, 0.0), (0.0, 0.0)], ['guide'] * 3,
                                  [{'x': 0.0}, {'x': 1.0}, {'x': 5.0}], [10.0, 10.0, 30.0]),
                           SelectionParams(weights=(1.0, 1.0), alpha=1.0, n=2), PracticeParams())
    decision = choice.decide((0.0, 0.0))
    assert decision.sub_goal == {'x': pytest.approx(0.5)} and set(decision.neighbours) == {100, 101}


def test_points_without_values_cannot_select_by_value() -> None:
    with pytest.raises(SelectionError, match='values are unknown'):
        selector([(0.0, 0.0)], ['guide'], [{'x': 0.0}], [float('nan')])


def decision(stamp_s: float, sequence: int, *, expected: float = 20.0, kind: str = 'guide') -> ActivePrimitive:
    return ActivePrimitive(stamp_ns=round(stamp_s * 1e9), sequence=sequence, kind=kind, sub_goal={'x': 0.1},
                           state=(0.0, 0.0), basis=(100, 101), basis_weights=(1.0, 0.5), basis_distances=(0.02, 0.03),
                           expected_cost_s=expected)


def event(stamp_s: float, kind: GameEventKind, game: int = 1) -> GameEvent:
    return GameEvent(stamp_ns=round(stamp_s * 1e9), game=game, kind=kind, x=0.0, y=0.0)


GAME = [event(0.0, GameEventKind.STARTED), decision(1.0, 1, expected=20.0), event(2.0, GameEventKind.FELL),
        decision(2.0, 2, kind=''), event(2.0, GameEventKind.RESUMED), decision(3.0, 3, expected=15.0),
        event(6.0, GameEventKind.GOAL), decision(6.0, 4, kind='')]


@pytest.mark.parametrize('seed', range(5))
def test_a_game_becomes_experiences_whatever_order_its_topics_arrive_in(seed: int) -> None:
    items = list(GAME)
    if seed:
        random.Random(seed).shuffle(items)
    tracker = ExperienceTracker(settle_ns=500_000_000)
    for item in items:
        tracker.add(item)
    early = tracker.ready(round(6.4e9))  # the goal is not settled yet
    experiences = early + tracker.ready(round(7e9))
    assert [(e.decision.sequence, e.failures, e.cost_s, e.target_s) for e in experiences] == \
        [(1, 1, pytest.approx(12.0), pytest.approx(27.0)), (3, 0, pytest.approx(3.0), pytest.approx(3.0))]
    assert [e.decision.sequence for e in early] == [1]


def test_the_time_a_hand_holds_the_marble_after_a_fall_is_not_the_primitives() -> None:
    tracker = ExperienceTracker()
    held = [event(0.0, GameEventKind.STARTED), decision(1.0, 1, expected=20.0), event(2.0, GameEventKind.FELL),
            decision(2.0, 2, kind=''), event(4.5, GameEventKind.RESUMED), decision(5.5, 3, expected=15.0)]
    for item in held:
        tracker.add(item)
    [experience] = tracker.ready(round(10e9))
    assert (experience.failures, experience.cost_s) == (1, pytest.approx(2.0 + 10.0))  # 4.5 s, less 2.5 s in the hand


def test_decisions_without_values_and_cut_off_games_teach_nothing() -> None:
    tracker = ExperienceTracker()
    for item in (event(0.0, GameEventKind.STARTED), decision(1.0, 1, expected=-1.0), decision(2.0, 2, expected=-1.0),
                 event(3.0, GameEventKind.GOAL), event(4.0, GameEventKind.STARTED, game=2), decision(5.0, 3),
                 event(6.0, GameEventKind.ABORTED, game=2), event(7.0, GameEventKind.STARTED, game=3),
                 decision(8.0, 4), event(9.0, GameEventKind.STARTED, game=4)):
        tracker.add(item)
    assert tracker.ready(round(10e9)) == []


def observed(path: Path) -> PrimitiveDatabase:
    database = PrimitiveDatabase(path, create=True, task='maze')
    for i, value in enumerate((30.0, 12.0)):
        database.add(PrimitiveInstance(kind='guide', start_state=(0.0, 0.0), sub_goal={'x': 0.1}, source='demo',
                                       game=1, start_ns=i, end_ns=i + 1), value=value)
    return database


@pytest.mark.parametrize(('one_step', 'targets'), [(False, [15.0, 3.0]), (True, [27.0, 3.0])])
def test_the_learner_commits_each_lesson_into_the_database(tmp_path: Path, one_step: bool, targets: list[float]) -> None:
    database = observed(tmp_path / 'p.db')
    ids = [int(i) for i in database.snapshot().ids]
    learner = Learner(database, LearningParams(learning_rate=0.5, one_step=one_step))
    for item in GAME:
        learner.add(item)
    added = learner.commit(round(10e9))
    snapshot = database.snapshot()
    assert len(added) == 2 and learner.lessons == 2 and list(snapshot.ids[-2:]) == added
    # The game's returns: 2 s + a fall, then 3 s to the goal; one step: 12 s plus the next decision's 15 s.
    # GAME's decisions name points 100 and 101, which this database lacks: only the new points have values.
    assert snapshot.values[-2:] == pytest.approx(targets)
    assert [snapshot.origins[i] for i in range(len(snapshot))] == ['observed', 'observed', 'practice', 'practice']
    decided = [ActivePrimitive(stamp_ns=round(12e9), sequence=5, kind='guide', sub_goal={'x': 0.2}, state=(0.0, 0.0),
                               basis=tuple(ids), basis_weights=(1.0, 0.5), basis_distances=(0.0, 0.0),
                               expected_cost_s=12.0),
               event(16.0, GameEventKind.GOAL, game=2)]
    for item in [event(11.0, GameEventKind.STARTED, game=2), *decided]:
        learner.add(item)
    assert learner.commit(round(17e9)) == [None]  # started on a point: that point learns, no copy is added
    values = database.snapshot().values
    # 4 s to the goal: 30 -> 30 + 0.5 (4 - 30) = 17; 12 -> 12 + 0.25 (4 - 12) = 10.
    assert values[:2] == pytest.approx([17.0, 10.0]) and len(values) == 4


def test_with_game_returns_a_game_that_never_reaches_its_goal_teaches_nothing(tmp_path: Path) -> None:
    database = observed(tmp_path / 'p.db')
    learner = Learner(database, LearningParams())
    for item in (event(0.0, GameEventKind.STARTED), decision(1.0, 1), decision(2.0, 2), decision(3.0, 3),
                 event(4.0, GameEventKind.ABORTED), event(5.0, GameEventKind.STARTED, game=2), decision(6.0, 4),
                 event(8.0, GameEventKind.GOAL, game=2)):
        learner.add(item)
    assert len(learner.commit(round(10e9))) == 1 and database.snapshot().values[-1] == pytest.approx(2.0)


def test_an_item_older_than_what_was_replayed_is_dropped_not_misplaced() -> None:
    tracker = ExperienceTracker()
    for item in GAME[:3]:
        tracker.add(item)
    tracker.ready(round(2e9))
    tracker.add(decision(0.5, 9))  # a latched decision of an earlier game, delivered late
    assert tracker.late == 1
    for item in GAME[3:]:
        tracker.add(item)
    assert [e.decision.sequence for e in tracker.ready(round(7e9))] == [1, 3]


def test_a_stopping_learner_learns_what_has_not_settled_yet(tmp_path: Path) -> None:
    learner = Learner(observed(tmp_path / 'p.db'), LearningParams(), settle_ns=10**12)
    for item in GAME:
        learner.add(item)
    assert learner.commit(round(7e9)) == []  # not settled
    assert len(learner.flush()) == 2


def test_a_valuable_point_across_a_wall_is_no_candidate_whatever_its_value() -> None:
    # The case: a cheap point just across a wall outweighed its distance cost (lambda d) and was chosen.
    data = points([(0.52, 0.0), (0.3, 0.0), (0.2, 0.0)], ['roll_to_corner', 'guide', 'leave_corner'],
                  [{'x': 1.0}, {'x': 2.0}, {'x': 3.0}], [1.0, 20.0, 30.0])
    wall = ValueSelector(data, PARAMS, PracticeParams(distance_cost_s=10.0),
                         reachable=lambda query, states, sub_goals: (states[:, 0] < 0.5) == (query[0] < 0.5))
    assert ValueSelector(data, PARAMS, PracticeParams(distance_cost_s=10.0)).decide((0.48, 0.0)).kind == 'roll_to_corner'
    decision = wall.decide((0.48, 0.0))
    assert decision.kind == 'guide' and decision.chooser == 101 and 100 not in decision.points
    assert wall.with_points(data).decide((0.48, 0.0)).kind == 'guide'  # a newer snapshot keeps the walls
    assert wall.decide((0.48, 0.0), exclude={101}).kind == 'leave_corner'
