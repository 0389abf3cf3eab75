"""Primitive selection by nearest neighbour and sub-goal generation by locally weighted learning.

The paper's section 3: the distance from a data point x to the query q is
``d = sqrt(sum_j w_j (x_j - q_j)^2)``; the nearest point chooses the primitive's kind (or, with
``vote > 1``, the kind most frequent among the ``vote`` nearest); the sub-goal is the kernel-
weighted average ``y(q) = sum y_i K(d_i) / sum K(d_i)``, ``K(d) = exp(-alpha d^2)``, over the
``n`` nearest points OF THAT KIND only, since sub-goals of different kinds mean different things.

Scaling each coordinate by sqrt(w_j) makes d the Euclidean distance, so k-d trees (one over all
points, one per kind) answer both queries in microseconds at a million points. The neighbours the
selection found are reused for the sub-goal whenever enough of them are of the chosen kind.

Near in the weighted distance is not always near on the task's ground: a maze point 2 cm away across a
wall is a place the marble cannot roll to, and doing what was done there (its corner, its wall) is
meaningless here, as is a corner whose way from here passes over a hole. A task may say which points a
state can use (a :data:`Reachability`, from its binding);
the others are not candidates, as are the points a caller excludes (the executive's, for points whose
primitive just ended at once here). The trees are searched for more neighbours until enough usable ones
are found, up to ``SEARCH_LIMIT``; when none of those is usable, the decision is made as if every point
were, rather than none.
"""

from __future__ import annotations

import math
from collections import Counter
from collections.abc import Callable, Collection, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy.spatial import cKDTree

from lfo_primitives_ros.framework.database import PointSet

__all__ = ['SEARCH_LIMIT', 'Decision', 'Reachability', 'SelectionError', 'SelectionParams', 'Selector', 'selection_params']

SEARCH_LIMIT = 256
"""The most neighbours a decision searches for usable ones. Farther points are far in the weighted distance
anyway, and a state from which nothing is usable (a marble seen inside a grown wall) must not cost a search
of the whole database: at 10^4 random points that took up to 145 ms."""

Reachability = Callable[[NDArray[np.float64], NDArray[np.float64], Sequence[Mapping[str, float]]], NDArray[np.bool_]]
"""``reachable(query, states, sub_goals)``: for each of M data points (its row of the M x D start ``states``
and its sub-goal), whether a decision at the D-dimensional state ``query`` may use it; vectorised over the
states, as it is asked at every decision. The sub-goal says where doing what was done there would take the
task from ``query`` (a maze corner across a hole is not a place to roll to)."""


class SelectionError(RuntimeError):
    """No decision can be made: an empty database, or a query of the wrong size."""


@dataclass(frozen=True, kw_only=True)
class SelectionParams:
    weights: tuple[float, ...]
    alpha: float = 1e4
    n: int = 2
    """Points of the chosen kind the sub-goal is averaged over (1: do what the nearest did)."""
    vote: int = 1
    """1: the nearest point chooses the kind (the paper's choice); N: a vote among the N nearest."""

    def __post_init__(self) -> None:
        if not self.weights or any(not (math.isfinite(w) and w >= 0) for w in self.weights):
            raise ValueError(f'weights {self.weights} must be finite and non-negative')
        if not (math.isfinite(self.alpha) and self.alpha >= 0):
            raise ValueError(f'alpha {self.alpha} must be finite and non-negative')
        if self.n < 1 or self.vote < 1:
            raise ValueError(f'n ({self.n}) and vote ({self.vote}) must be at least 1')


def selection_params(values: Mapping[str, Any]) -> SelectionParams:
    """The selector's parameters (a node's declared values, or a file's) as :class:`SelectionParams`.

    The one place both the node and in-process experiments turn names into parameters, so a missing
    one takes the same default in both. Raises ValueError without ``weights``.
    """
    if 'weights' not in values:
        raise ValueError('no weights')
    return SelectionParams(weights=tuple(values['weights']), alpha=values.get('alpha', SelectionParams.alpha),
                           n=values.get('n', SelectionParams.n), vote=values.get('vote', SelectionParams.vote))


@dataclass(frozen=True, kw_only=True)
class Decision:
    kind: str
    sub_goal: dict[str, float]
    neighbours: tuple[int, ...]
    """Database ids of the points the sub-goal was made from, nearest first."""
    distances: tuple[float, ...]
    weights: tuple[float, ...] = ()
    """Each neighbour's share in the sub-goal, the largest 1: what learning credits the outcome to."""
    expected_cost_s: float = -1.0
    """The value of the decision's state (s to go, penalties included); negative when not estimated."""
    chooser: int = -1
    """Database id of the point that chose the kind (the nearest of it, or the best by value)."""

    @property
    def points(self) -> frozenset[int]:
        """Every point the decision was made from: the chooser and the neighbours."""
        return frozenset((self.chooser, *self.neighbours))


class Selector:
    def __init__(self, points: PointSet, params: SelectionParams, *, reachable: Reachability | None = None) -> None:
        if len(points) == 0:
            raise SelectionError('the primitive database is empty: nothing has been observed yet')
        if points.states.shape[1] != len(params.weights):
            raise SelectionError(f'the database holds {points.states.shape[1]}-dimensional states but '
                                 f'{len(params.weights)} weights are configured')
        self.points = points
        self.params = params
        self.reachable = reachable
        self._scale: NDArray[np.float64] = np.sqrt(np.asarray(params.weights, dtype=float))
        scaled = points.states * self._scale
        self._tree = cKDTree(scaled)
        self._by_kind: dict[int, tuple[NDArray[np.intp], cKDTree]] = {}
        for code in range(len(points.kind_names)):
            members = np.flatnonzero(points.kinds == code)
            self._by_kind[code] = (members, cKDTree(scaled[members]))
        self._k = max(params.vote, params.n * 4)

    @property
    def revision(self) -> int:
        return self.points.revision

    def decide(self, query: Sequence[float], *, exclude: Collection[int] = ()) -> Decision:
        """The decision at ``query``, from points reachable from it and not among the ids in ``exclude``."""
        state = self._state(query)
        index, distances = self._nearest(state, self._k, exclude)
        kinds = self.points.kinds[index]
        if self.params.vote == 1:
            code = int(kinds[0])
        else:
            votes = Counter(kinds[:self.params.vote].tolist())
            best = max(votes.values())
            code = next(int(c) for c in kinds[:self.params.vote] if votes[int(c)] == best)  # ties: nearest wins
        same = kinds == code
        if same.sum() >= self.params.n:
            chosen, chosen_d = index[same][:self.params.n], distances[same][:self.params.n]
        else:
            chosen, chosen_d = self._nearest(state, self.params.n, exclude, self._by_kind[code])
        weights = self.kernel_weights(chosen_d)
        return Decision(kind=self.points.kind_names[code], sub_goal=self.blend(chosen, weights),
                        neighbours=tuple(int(self.points.ids[i]) for i in chosen),
                        distances=tuple(float(d) for d in chosen_d), weights=tuple(float(w) for w in weights),
                        chooser=int(self.points.ids[chosen[0]]))

    def _nearest(self, state: NDArray[np.float64], k: int, exclude: Collection[int],
                 subset: tuple[NDArray[np.intp], cKDTree] | None = None) -> tuple[NDArray[np.intp], NDArray[np.float64]]:
        """The ``k`` nearest points usable from ``state`` (of ``subset``: its members and their tree), nearest
        first, and their distances; the nearest of all when none is usable.

        The tree is asked for four times as many each round until ``k`` usable ones are among them (or
        ``SEARCH_LIMIT`` were asked for), so the usual decision, where the nearest are usable, costs one query.
        """
        members, tree = subset if subset is not None else (None, self._tree)
        q, limit = state * self._scale, min(tree.n, max(k, SEARCH_LIMIT))
        wanted = min(k, limit)
        while True:
            distances, local = tree.query(q, k=wanted)
            distances, local = np.atleast_1d(distances), np.atleast_1d(local)
            index = local if members is None else members[local]
            usable = self._usable(state, index, exclude)
            if usable.sum() >= k or wanted == limit:
                break
            wanted = min(wanted * 4, limit)
        if not usable.any():
            return index[:k], distances[:k]
        return index[usable][:k], distances[usable][:k]

    def _usable(self, state: NDArray[np.float64], index: NDArray[np.intp], exclude: Collection[int]) -> NDArray[np.bool_]:
        """Which of the points ``index`` a decision at ``state`` may use."""
        usable = ~np.isin(self.points.ids[index], list(exclude)) if exclude else np.ones(len(index), dtype=bool)
        if self.reachable is not None and usable.any():
            candidates = index[usable]
            usable[usable] = self.reachable(state, self.points.states[candidates],
                                            [self.points.sub_goals[int(i)] for i in candidates])
        return usable

    def _state(self, query: Sequence[float]) -> NDArray[np.float64]:
        """``query`` as an array; SelectionError for one of the wrong size or not finite."""
        state: NDArray[np.float64] = np.asarray(query, dtype=float)
        if state.shape != self._scale.shape or not np.all(np.isfinite(state)):
            raise SelectionError(f'query {list(query)} is not a finite {len(self._scale)}-dimensional state')
        return state

    def kernel_weights(self, distances: NDArray[np.float64], log_bias: NDArray[np.float64] | float = 0.0) -> NDArray[np.float64]:
        """``K(d) * exp(log_bias)`` scaled so the largest is 1, computed in logs.

        Scaling cancels in the weighted average, and in logs a query far from every point (where
        each K(d) underflows to zero) still gets the weights' true proportions.
        """
        log_w = -self.params.alpha * distances**2 + log_bias
        weights: NDArray[np.float64] = np.exp(log_w - log_w.max())
        return weights

    def blend(self, chosen: NDArray[np.intp], weights: NDArray[np.float64]) -> dict[str, float]:
        """The weighted average of the chosen points' sub-goals (paper, eq. 2), key by key."""
        goals = [self.points.sub_goals[int(i)] for i in chosen]
        shared = set(goals[0]).intersection(*goals[1:])  # points recognised by another version may lack a key
        total = float(weights.sum())
        return {key: float(sum(g[key] * w for g, w in zip(goals, weights, strict=True)) / total)
                for key in goals[0] if key in shared}
