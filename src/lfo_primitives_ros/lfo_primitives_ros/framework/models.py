"""Environment models learned by locally weighted learning (Atkeson, Moore & Schaal, "Locally weighted learning").

Action generation needs to know how the world answers an action: what comes out of an impact, how a
moving object slows. The paper learns these models from what it observed, and so does this module,
for any task: a model is a set of observed (input, output) pairs, and a query is answered by locally
weighted linear regression (LWR) around it:

- Distance: ``d^2 = sum_j ((x_j - q_j) / scale_j)^2``. Inputs of different units (m/s, rad) become
  comparable through ``scales``, the change of each input that counts as one unit of distance.
- Kernel: ``K(d) = exp(-alpha d^2)``, the selection's kernel (:mod:`.selection`), over the ``neighbours``
  nearest points only (a k-d tree finds them). Points beyond them weigh ``exp(-alpha d_K^2)`` or less;
  with enough neighbours for the data's density that is nothing, and a query costs tens of microseconds
  whatever the number of points, which the controllers' 60 Hz loop needs (they query several times a frame).
- Fit: a linear function of ``x - q`` by weighted least squares with a small ridge on the slopes. The
  intercept is the answer and the slopes are the local Jacobian (d outputs / d inputs), which inverting
  a model (which input gives a wanted output) needs; a physical model that is linear (an impact's
  restitution) is then recovered exactly, which a weighted average (zero-order LWL) would bias at the
  data's edges.
- Support: ``sum K(d_i)``, the effective number of points behind the answer. Below ``min_support`` the
  query is *far* from the data.

Far queries: :meth:`LocalModel.predict` answers them (with the fit of the nearest points, weighted
relative to the nearest one) and sets :attr:`Prediction.far`; it does not raise. Why a flag: for a
controller a query out of the data is an ordinary event of play (a shot nobody made yet), and what to do
about it is its decision (another target, a cautious shot, falling back on a nominal model), made at 60 Hz
without an exception per frame, with the best guess and its support in hand. What makes the flag hard to
ignore: every result built on predictions carries ``far`` and ``support`` on, and
:meth:`Prediction.require` raises :class:`FarQuery` for a caller that must not act on a guess.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.spatial import cKDTree

__all__ = ['FarQuery', 'LocalModel', 'Prediction']


class FarQuery(RuntimeError):
    """A prediction was required where the data do not support one."""


@dataclass(frozen=True, slots=True, eq=False)
class Prediction:
    """A model's answer at a query: the value, its local Jacobian, how much data backs it.

    ``jacobian[o, i]`` is d output o / d input i at the query. ``support`` is the effective number of
    points behind the answer (the sum of their kernel weights; ``math.inf`` for a model that is not
    learned). ``far`` says the support is below the model's threshold: the value is then a guess from the
    nearest data, to be checked before it is acted on.
    """

    value: NDArray[np.float64]
    jacobian: NDArray[np.float64]
    support: float
    far: bool

    def require(self) -> Prediction:
        """This prediction, or :class:`FarQuery` if the data do not support it."""
        if self.far:
            raise FarQuery(f'prediction {self.value.tolist()} rests on {self.support:.3g} effective points')
        return self


class LocalModel:
    """Locally weighted linear regression over observed (input, output) pairs (see the module's doc).

    ``inputs`` is N x I, ``outputs`` N x O, N >= 1, all finite. ``scales`` (I positive values) is the
    change of each input that counts as one unit of distance; ``alpha`` the kernel's sharpness in those
    units (``K = exp(-alpha d^2)``: 0.5 makes one unit the kernel's standard deviation); ``neighbours`` how
    many nearest points a query fits; ``ridge`` the regularisation of the slopes, relative to the nearest
    point's weight (it keeps a fit on collinear or few points finite, and pulls its slopes to zero, not its
    value); ``min_support`` the effective number of points below which a query is far.
    """

    def __init__(self, inputs: ArrayLike, outputs: ArrayLike, *, scales: Sequence[float], alpha: float = 0.5,
                 neighbours: int = 48, ridge: float = 1e-6, min_support: float = 3.0) -> None:
        x = np.asarray(inputs, dtype=float)
        y = np.asarray(outputs, dtype=float)
        if x.ndim != 2 or y.ndim != 2 or len(x) != len(y) or len(x) == 0:
            raise ValueError(f'a local model needs N x I inputs and N x O outputs, N >= 1: got {x.shape} and {y.shape}')
        if not (np.all(np.isfinite(x)) and np.all(np.isfinite(y))):
            raise ValueError('a local model\'s inputs and outputs must be finite')
        s = np.asarray(scales, dtype=float)
        if s.shape != (x.shape[1],) or not np.all(np.isfinite(s)) or not np.all(s > 0):
            raise ValueError(f'scales must be {x.shape[1]} positive numbers, one per input: got {list(scales)}')
        if not (math.isfinite(alpha) and alpha > 0):
            raise ValueError(f'alpha {alpha} must be positive')
        if neighbours < 1 or not (math.isfinite(ridge) and ridge >= 0) or not (math.isfinite(min_support) and min_support > 0):
            raise ValueError(f'neighbours {neighbours} must be >= 1, ridge {ridge} >= 0, min_support {min_support} > 0')
        self.inputs, self.outputs = x, y
        self.scales = s
        self.alpha, self.ridge, self.min_support = float(alpha), float(ridge), float(min_support)
        self._k = min(int(neighbours), len(x))
        self._inverse_scales = 1.0 / s
        scaled = x * self._inverse_scales
        self._tree = cKDTree(scaled)
        # Each point's row of the regression, [1, scaled inputs, outputs]: a query takes its neighbours' rows in
        # one indexing and forms the normal equations' both sides in one product (a query's cost is numpy calls).
        self._rows = np.column_stack([np.ones(len(x)), scaled, y])
        n_in = x.shape[1]
        self._fit = slice(0, n_in + 1)
        self._inputs = slice(1, n_in + 1)
        self._penalty = np.eye(n_in + 1) * self.ridge
        self._penalty[0, 0] = 0.0  # the intercept is the answer: the ridge pulls slopes only

    @property
    def size(self) -> int:
        return len(self.inputs)

    @property
    def input_count(self) -> int:
        return self.inputs.shape[1]

    def predict(self, query: ArrayLike) -> Prediction:
        """The fit at ``query`` (I finite values); ValueError for a query of the wrong size or not finite."""
        q = np.asarray(query, dtype=float)
        if q.shape != self.scales.shape or not math.isfinite(float(q.sum())):  # NaN and inf carry into the sum
            raise ValueError(f'query {np.atleast_1d(q).tolist()} is not {len(self.scales)} finite inputs')
        qs = q * self._inverse_scales
        distances, index = self._tree.query(qs, k=self._k)
        if self._k == 1:
            distances, index = np.array([distances]), np.array([index])
        log_w = -self.alpha * distances * distances
        support = float(np.exp(log_w).sum())
        # Weighted relative to the nearest point: the same fit near the data (the nearest weighs ~1 there),
        # and far from it a fit of the nearest points rather than zeros underflowing into the ridge.
        w = np.exp(log_w - log_w[0])
        rows = self._rows[index]
        rows[:, self._inputs] -= qs
        normal = (rows[:, self._fit] * w[:, None]).T @ rows
        n = normal.shape[0]
        beta = np.linalg.solve(normal[:, :n] + self._penalty, normal[:, n:])
        jacobian = beta[1:].T * self._inverse_scales  # slopes were per scaled unit
        return Prediction(value=beta[0], jacobian=jacobian, support=support, far=support < self.min_support)
