"""The confidence intervals Fig. 6's claims rest on."""

from __future__ import annotations

import math

import numpy as np
import pytest

from lfo_sim_bridge.statistics import mean_interval


def test_five_samples_give_students_t_interval() -> None:
    t = mean_interval([1.0, 2.0, 3.0, 4.0, 5.0])
    half = 2.7764451 * math.sqrt(2.5) / math.sqrt(5)  # t(0.975, 4) * sd / sqrt(n)
    assert (t.mean, t.low, t.high, t.n) == pytest.approx((3.0, 3.0 - half, 3.0 + half, 5))
    assert t.excludes(0.0) and not t.excludes(3.5)


def test_the_interval_covers_the_true_mean_about_as_often_as_it_says() -> None:
    rng = np.random.default_rng(0)
    covered = sum(not mean_interval(rng.normal(1.0, 2.0, 5).tolist()).excludes(1.0) for _ in range(2000))
    assert 0.93 < covered / 2000 < 0.97


def test_one_sample_has_no_interval_and_bad_input_is_refused() -> None:
    t = mean_interval([4.0])
    assert t.mean == 4.0 and math.isnan(t.low) and math.isnan(t.high) and not t.excludes(0.0)
    with pytest.raises(ValueError, match='finite samples'):
        mean_interval([])
    with pytest.raises(ValueError, match='finite samples'):
        mean_interval([1.0, math.nan])
    with pytest.raises(ValueError, match='confidence'):
        mean_interval([1.0, 2.0], confidence=1.0)
