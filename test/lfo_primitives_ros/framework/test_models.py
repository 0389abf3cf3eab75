"""Environment models by locally weighted regression: what they recover, how much data backs them, far queries."""

from __future__ import annotations

import math

import numpy as np
import pytest

from lfo_primitives_ros.framework.models import FarQuery, LocalModel


def _linear(n: int, seed: int = 0, noise: float = 0.0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    x = rng.uniform(-2.0, 2.0, (n, 3))
    slopes = np.array([[1.5, -0.5, 2.0], [0.0, 1.0, -1.0]])
    y = x @ slopes.T + np.array([0.3, -1.0]) + rng.normal(0.0, noise, (n, 2))
    return x, y, slopes


def test_a_linear_function_is_recovered_with_its_jacobian() -> None:
    x, y, slopes = _linear(800)
    model = LocalModel(x, y, scales=(0.5, 0.5, 0.5))
    prediction = model.predict((0.2, -0.4, 1.1))
    assert prediction.value == pytest.approx(slopes @ (0.2, -0.4, 1.1) + (0.3, -1.0), abs=1e-5)
    assert prediction.jacobian == pytest.approx(slopes, abs=1e-4)
    assert not prediction.far


def test_noise_is_averaged_away_not_reproduced() -> None:
    x, y, slopes = _linear(2000, noise=0.05)
    model = LocalModel(x, y, scales=(0.5, 0.5, 0.5))
    queries = np.random.default_rng(1).uniform(-1.0, 1.0, (50, 3))
    errors = [model.predict(q).value - (slopes @ q + (0.3, -1.0)) for q in queries]
    assert float(np.sqrt(np.mean(np.square(errors)))) < 0.02  # well under the noise's 0.05


def test_a_nonlinear_function_is_followed_locally() -> None:
    rng = np.random.default_rng(2)
    x = rng.uniform(0.0, 2 * math.pi, (600, 1))
    model = LocalModel(x, np.sin(x), scales=(0.05,))
    for q in (0.5, 1.6, 3.0, 4.7):
        prediction = model.predict((q,))
        assert prediction.value[0] == pytest.approx(math.sin(q), abs=2e-3)
        assert prediction.jacobian[0, 0] == pytest.approx(math.cos(q), abs=0.03)


def test_support_counts_the_points_near_the_query() -> None:
    x = np.zeros((10, 1))
    model = LocalModel(x, np.ones((10, 1)), scales=(1.0,), alpha=0.5)
    assert model.predict((0.0,)).support == pytest.approx(10.0)
    assert model.predict((1.0,)).support == pytest.approx(10.0 * math.exp(-0.5))
    dense = LocalModel(np.linspace(0, 1, 200)[:, None], np.zeros((200, 1)), scales=(0.1,))
    sparse = LocalModel(np.linspace(0, 1, 20)[:, None], np.zeros((20, 1)), scales=(0.1,))
    assert dense.predict((0.5,)).support > 5 * sparse.predict((0.5,)).support


def test_a_query_far_from_the_data_is_flagged_and_refused_on_request() -> None:
    x, y, _ = _linear(400)
    model = LocalModel(x, y, scales=(0.5, 0.5, 0.5), min_support=3.0)
    inside, outside = model.predict((0.0, 0.0, 0.0)), model.predict((6.0, 0.0, 0.0))
    assert not inside.far and inside.require() is inside
    assert outside.far and outside.support < 3.0
    with pytest.raises(FarQuery, match='effective points'):
        outside.require()
    # The far answer is still the nearest data's fit, finite, for a caller that falls back on it knowingly.
    assert np.all(np.isfinite(outside.value)) and np.all(np.isfinite(outside.jacobian))


def test_few_or_collinear_points_give_a_finite_answer() -> None:
    single = LocalModel([[1.0, 2.0]], [[5.0]], scales=(1.0, 1.0))
    assert single.predict((1.0, 2.0)).value[0] == pytest.approx(5.0)
    line = LocalModel([[t, 2 * t] for t in np.linspace(0, 1, 20)], [[t] for t in np.linspace(0, 1, 20)], scales=(1.0, 1.0))
    prediction = line.predict((0.5, 1.0))
    assert prediction.value[0] == pytest.approx(0.5, abs=1e-6)
    assert np.all(np.isfinite(prediction.jacobian))


@pytest.mark.parametrize('bad', [dict(inputs=np.zeros((0, 2)), outputs=np.zeros((0, 1))),
                                 dict(inputs=np.zeros((3, 2)), outputs=np.zeros((2, 1))),
                                 dict(inputs=[[math.nan, 0.0]], outputs=[[0.0]])])
def test_malformed_data_is_refused(bad: dict[str, object]) -> None:
    with pytest.raises(ValueError):
        LocalModel(bad['inputs'], bad['outputs'], scales=(1.0, 1.0))


def test_bad_queries_and_parameters_are_refused() -> None:
    model = LocalModel([[0.0, 0.0], [1.0, 1.0]], [[0.0], [1.0]], scales=(1.0, 1.0))
    for query in ((0.0,), (math.nan, 0.0), (0.0, 0.0, 0.0)):
        with pytest.raises(ValueError, match='finite inputs'):
            model.predict(query)
    with pytest.raises(ValueError, match='scales'):
        LocalModel([[0.0, 0.0]], [[0.0]], scales=(1.0, 0.0))
    with pytest.raises(ValueError, match='alpha'):
        LocalModel([[0.0, 0.0]], [[0.0]], scales=(1.0, 1.0), alpha=-1.0)
