"""Means with their confidence intervals, for experiments repeated on a few seeds.

A learning curve from one seed is one draw of a noisy process: the paper's Fig. 6 is one run on a
robot, but in simulation a claim that practice lowers the cost is only as good as its spread over
independent runs. Each seed's run is one sample; with five of them the interval comes from
Student's t distribution, not the normal one (t(0.975, 4) = 2.78 against 1.96).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from scipy import stats

__all__ = ['Interval', 'mean_interval']


@dataclass(frozen=True, slots=True)
class Interval:
    mean: float
    low: float
    high: float
    n: int
    """Samples; with one, the bounds are NaN (one run says nothing of its spread)."""

    def excludes(self, value: float) -> bool:
        """Whether ``value`` lies outside the interval (False when the interval is unknown)."""
        return value < self.low or value > self.high


def mean_interval(samples: Sequence[float], confidence: float = 0.95) -> Interval:
    """The mean of independent samples and its two-sided ``confidence`` interval (Student's t)."""
    if not 0.0 < confidence < 1.0:
        raise ValueError(f'confidence must be within (0, 1), got {confidence}')
    values = np.asarray(samples, dtype=float)
    if values.size == 0 or not np.all(np.isfinite(values)):
        raise ValueError(f'need finite samples, got {list(samples)}')
    mean = float(values.mean())
    if values.size == 1:
        return Interval(mean, math.nan, math.nan, 1)
    half = float(stats.t.ppf(0.5 + confidence / 2, values.size - 1) * values.std(ddof=1) / math.sqrt(values.size))
    return Interval(mean, mean - half, mean + half, int(values.size))
