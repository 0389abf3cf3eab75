"""Primitive selection by nearest neighbour and sub-goal generation by locally weighted learning.

The paper's section 3: the distance from a data point x to the query q is
``d = sqrt(sum_j w_j (x_j - q_j)^2)``; the nearest point chooses the primitive's kind (or, with
``vote > 1``, the kind most frequent among the ``vote`` nearest); the sub-goal is the kernel-
weighted average ``y(q) = sum y_i K(d_i) / sum K(d_i)``, ``K(d) = exp(-alpha d^2)``, over the
``n`` nearest points OF THAT KIND only, since sub-goals of different kinds mean different things.

Scaling each coordinate by sqrt(w_j) makes d the Euclidean distance, so k-d trees (one over all
points, one per kind) answer both queries in microseconds at a million points. The neighbours the
selection found are reused for the sub-goal whenever enough of them are of the chosen kind.
"""

from __future__ import annotations

import math
from collections import Counter
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy.spatial import cKDTree

from lfo_primitives_ros.framework.database import PointSet

__all__ = ['Decision', 'SelectionError', 'SelectionParams', 'Selector', 'selection_params']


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


class Selector:
    def __init__(self, points: PointSet, params: SelectionParams) -> None:
        if len(points) == 0:
            raise SelectionError('the primitive database is empty: nothing has been observed yet')
        if points.states.shape[1] != len(params.weights):
            raise SelectionError(f'the database holds {points.states.shape[1]}-dimensional states but '
                                 f'{len(params.weights)} weights are configured')
        self.points = points
        self.params = params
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

    def decide(self, query: Sequence[float]) -> Decision:
        q = self._scaled(query)
        k = min(self._k, len(self.points))
        distances, index = self._tree.query(q, k=k)
        distances, index = np.atleast_1d(distances), np.atleast_1d(index)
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
            members, tree = self._by_kind[code]
            m = min(self.params.n, len(members))
            chosen_d, local = tree.query(q, k=m)
            chosen_d, local = np.atleast_1d(chosen_d), np.atleast_1d(local)
            chosen = members[local]
        weights = self.kernel_weights(chosen_d)
        return Decision(kind=self.points.kind_names[code], sub_goal=self.blend(chosen, weights),
                        neighbours=tuple(int(self.points.ids[i]) for i in chosen),
                        distances=tuple(float(d) for d in chosen_d), weights=tuple(float(w) for w in weights))

    def _scaled(self, query: Sequence[float]) -> NDArray[np.float64]:
        """``query`` in the trees' coordinates; SelectionError for one of the wrong size or not finite."""
        q: NDArray[np.float64] = np.asarray(query, dtype=float)
        if q.shape != self._scale.shape or not np.all(np.isfinite(q)):
            raise SelectionError(f'query {list(query)} is not a finite {len(self._scale)}-dimensional state')
        return q * self._scale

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
