"""Selection by nearest neighbour and sub-goals by locally weighted learning (the paper, section 3)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from lfo_primitives_ros.framework.database import PointSet
from lfo_primitives_ros.framework.selection import SEARCH_LIMIT, SelectionError, SelectionParams, Selector
from support.primitives import points

DATA = points(
    [(0.0, 0.0), (0.1, 0.0), (0.2, 0.0), (1.0, 0.0), (1.1, 0.0)],
    ['guide', 'guide', 'guide', 'roll_off_wall', 'roll_off_wall'],
    [{'vx': 1.0}, {'vx': 2.0}, {'vx': 3.0}, {'exit_vx': 10.0, 'tilt': 0.01}, {'exit_vx': 20.0, 'tilt': 0.02}],
)


def test_the_nearest_point_chooses_the_kind() -> None:
    selector = Selector(DATA, SelectionParams(weights=(1.0, 1.0), alpha=0.0, n=1))
    assert selector.decide((0.05, 0.0)).kind == 'guide'
    assert selector.decide((0.9, 0.0)).kind == 'roll_off_wall'


def test_weights_scale_the_distance() -> None:
    assert Selector(DATA, SelectionParams(weights=(1.0, 1.0), alpha=0.0, n=1)).decide((0.65, 0.0)).kind == 'roll_off_wall'
    decision = Selector(DATA, SelectionParams(weights=(0.01, 1.0), alpha=0.0, n=1)).decide((0.45, 0.0))
    assert decision.distances[0] == pytest.approx(math.sqrt(0.01 * 0.25**2))


def test_the_sub_goal_is_the_kernel_weighted_average_of_the_n_nearest_of_that_kind() -> None:
    alpha = 50.0
    decision = Selector(DATA, SelectionParams(weights=(1.0, 1.0), alpha=alpha, n=2)).decide((0.12, 0.0))
    assert decision.kind == 'guide' and decision.neighbours == (101, 102)
    k1, k2 = math.exp(-alpha * 0.02**2), math.exp(-alpha * 0.08**2)
    assert decision.sub_goal == {'vx': pytest.approx((2.0 * k1 + 3.0 * k2) / (k1 + k2))}


def test_sub_goals_of_different_kinds_are_never_mixed() -> None:
    # The two nearest points are a wall point and a guide point; n=2 must take two wall points.
    decision = Selector(DATA, SelectionParams(weights=(1.0, 1.0), alpha=1.0, n=2)).decide((0.95, 0.0))
    assert decision.kind == 'roll_off_wall' and set(decision.sub_goal) == {'exit_vx', 'tilt'}
    assert decision.neighbours == (103, 104)


def test_n_of_one_does_what_the_nearest_did() -> None:
    decision = Selector(DATA, SelectionParams(weights=(1.0, 1.0), alpha=5.0, n=1)).decide((1.09, 0.0))
    assert decision.sub_goal == {'exit_vx': 20.0, 'tilt': 0.02}


def test_a_vote_among_the_nearest_can_overrule_the_nearest() -> None:
    data = points([(0.0,), (0.1,), (0.11,), (0.12,)], ['a', 'b', 'b', 'b'], [{'v': 0.0}] * 4)
    assert Selector(data, SelectionParams(weights=(1.0,), alpha=0.0, n=1)).decide((0.04,)).kind == 'a'
    assert Selector(data, SelectionParams(weights=(1.0,), alpha=0.0, n=1, vote=3)).decide((0.04,)).kind == 'b'


def test_a_query_beyond_the_kernel_falls_back_to_the_nearest() -> None:
    decision = Selector(DATA, SelectionParams(weights=(1.0, 1.0), alpha=1e6, n=3)).decide((5.0, 5.0))
    assert decision.sub_goal == {'exit_vx': 20.0, 'tilt': 0.02}


def test_too_few_points_of_the_kind_uses_all_there_are() -> None:
    decision = Selector(DATA, SelectionParams(weights=(1.0, 1.0), alpha=0.0, n=4)).decide((1.0, 0.0))
    assert decision.neighbours == (103, 104) and decision.sub_goal['exit_vx'] == pytest.approx(15.0)


@pytest.mark.parametrize(('query', 'reason'), [((0.0,), 'not a finite 2-dimensional'), ((math.nan, 0.0), 'not a finite')])
def test_bad_queries_are_refused(query: tuple[float, ...], reason: str) -> None:
    with pytest.raises(SelectionError, match=reason):
        Selector(DATA, SelectionParams(weights=(1.0, 1.0), alpha=0.0)).decide(query)


def test_an_empty_or_mismatched_database_is_refused() -> None:
    empty = PointSet(ids=np.empty(0, np.int64), states=np.empty((0, 0)), kinds=np.empty(0, np.int32), kind_names=(),
                     sub_goals=(), origins=(), values=np.empty(0), revision=0)
    with pytest.raises(SelectionError, match='empty'):
        Selector(empty, SelectionParams(weights=(1.0, 1.0), alpha=0.0))
    with pytest.raises(SelectionError, match='2-dimensional states but 6 weights'):
        Selector(DATA, SelectionParams(weights=(1.0,) * 6, alpha=0.0))


def test_decisions_match_a_brute_force_search_on_random_data() -> None:
    rng = np.random.default_rng(1)
    states = rng.uniform(-1, 1, (500, 3))
    kinds = [str(k) for k in rng.integers(0, 4, 500)]
    data = points([tuple(s) for s in states], kinds, [{'y': float(i)} for i in range(500)])
    weights = np.array([2.0, 0.5, 1.0])
    selector = Selector(data, SelectionParams(weights=tuple(weights), alpha=3.0, n=5))
    for q in rng.uniform(-1, 1, (50, 3)):
        d = np.sqrt(((states - q) ** 2 * weights).sum(axis=1))
        kind = kinds[int(np.argmin(d))]
        same = [i for i in np.argsort(d) if kinds[i] == kind][:5]
        k = np.exp(-3.0 * d[same] ** 2)
        decision = selector.decide(q)
        assert decision.kind == kind
        assert decision.sub_goal['y'] == pytest.approx(float((np.array(same) * k).sum() / k.sum()))


def _same_side_of_a_wall_at(wall_x: float):
    """A task's reachability: a wall across the first coordinate at ``wall_x``."""
    return lambda query, states, sub_goals: (states[:, 0] < wall_x) == (query[0] < wall_x)


ACROSS = points([(0.6, 0.0), (0.2, 0.0), (0.1, 0.0)], ['guide', 'roll_off_wall', 'roll_off_wall'],
                [{'vx': 1.0}, {'vx': 2.0}, {'vx': 3.0}])


def test_a_point_across_a_wall_is_not_near_however_near_it_is() -> None:
    params = SelectionParams(weights=(1.0, 1.0), alpha=0.0, n=2)
    assert Selector(ACROSS, params).decide((0.45, 0.0)).kind == 'guide'
    decision = Selector(ACROSS, params, reachable=_same_side_of_a_wall_at(0.5)).decide((0.45, 0.0))
    assert decision.kind == 'roll_off_wall' and decision.neighbours == (101, 102) and decision.chooser == 101


def test_a_point_whose_sub_goal_the_task_cannot_reach_from_here_is_not_usable() -> None:
    # The task sees each candidate's own sub-goal beside its start: the nearest's goal (vx 1) lies beyond a hole.
    seen: list[tuple[float, ...]] = []

    def reachable(query, states, sub_goals):
        seen.extend((float(state[0]), goal['vx']) for state, goal in zip(states, sub_goals, strict=True))
        return np.array([goal['vx'] != 1.0 for goal in sub_goals])

    decision = Selector(ACROSS, SelectionParams(weights=(1.0, 1.0), alpha=0.0, n=2), reachable=reachable).decide((0.45, 0.0))
    assert decision.kind == 'roll_off_wall' and 100 not in decision.points
    assert (0.6, 1.0) in seen and (0.2, 2.0) in seen  # each start with its own sub-goal


def test_the_search_goes_on_past_many_points_across_a_wall_to_the_usable_ones() -> None:
    across = [(0.51 + 0.01 * i, 0.0) for i in range(40)]
    data = points([*across, (-1.0, 0.0), (-1.2, 0.0)], ['guide'] * 40 + ['leave_corner'] * 2,
                  [{'vx': 0.0}] * 40 + [{'vx': 5.0}, {'vx': 7.0}])
    decision = Selector(data, SelectionParams(weights=(1.0, 1.0), alpha=0.0, n=2),
                        reachable=_same_side_of_a_wall_at(0.5)).decide((0.49, 0.0))
    assert decision.kind == 'leave_corner' and decision.sub_goal == {'vx': 6.0} and decision.neighbours == (140, 141)


def test_excluded_points_are_not_candidates_and_with_none_usable_the_nearest_decide() -> None:
    params = SelectionParams(weights=(1.0, 1.0), alpha=0.0, n=1)
    selector = Selector(ACROSS, params)
    assert selector.decide((0.45, 0.0), exclude={100}).neighbours == (101,)
    assert selector.decide((0.45, 0.0), exclude={100, 101}).points == {102}
    assert selector.decide((0.45, 0.0), exclude={100, 101, 102}).neighbours == (100,)  # nothing usable: as if all were


def test_the_sub_goal_of_a_kind_scarce_among_the_nearest_is_made_from_usable_points_of_it() -> None:
    guides = [(0.1 + 0.01 * i, 0.0) for i in range(10)]
    data = points([(0.05, 0.0), (0.6, 0.0), (-3.0, 0.0), *guides], ['roll_off_wall'] * 3 + ['guide'] * 10,
                  [{'vx': 1.0}, {'vx': 2.0}, {'vx': 3.0}] + [{'vx': 0.0}] * 10)
    decision = Selector(data, SelectionParams(weights=(1.0, 1.0), alpha=0.0, n=2),
                        reachable=_same_side_of_a_wall_at(0.5)).decide((0.0, 0.0))
    assert decision.kind == 'roll_off_wall' and decision.neighbours == (100, 102)  # not 101, across the wall


def test_past_the_search_limit_with_nothing_usable_the_nearest_decide() -> None:
    # A state from which none of the SEARCH_LIMIT nearest is usable (a marble seen inside a wall): bounded work.
    across = [(0.51 + 1e-4 * i, 0.0) for i in range(SEARCH_LIMIT)]
    data = points([*across, (-1.0, 0.0)], ['guide'] * SEARCH_LIMIT + ['leave_corner'], [{'vx': 0.0}] * (SEARCH_LIMIT + 1))
    decision = Selector(data, SelectionParams(weights=(1.0, 1.0), alpha=0.0, n=1),
                        reachable=_same_side_of_a_wall_at(0.5)).decide((0.49, 0.0))
    assert decision.kind == 'guide' and decision.neighbours == (100,)
