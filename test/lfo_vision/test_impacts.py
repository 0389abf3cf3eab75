"""A marble driven into the walls: the tracker's estimates right after each impact against those on straight runs."""

from __future__ import annotations

import pytest

from lfo_vision.kalman import ConstantVelocityFilter

from .tilting import Errors, run_into_walls


def _errors(restitution: float, **tracker: float) -> Errors:
    # The mapping made from every image: what the filter does at an impact, not how the mapping
    # follows the board between refreshes (test_mapping).
    return run_into_walls(restitution, calibration_period_s=0.0, **tracker)


@pytest.mark.parametrize('restitution', [0.3, 0.6])
def test_after_an_impact_the_estimate_is_as_good_as_on_a_straight_run_and_the_velocity_restarts(restitution) -> None:
    errors = _errors(restitution)
    assert len(errors.after) >= 10
    worst_straight = max(p for p, _ in errors.straight)
    assert max(p for impact in errors.after for p, _ in impact[:2]) <= worst_straight * 1.05  # measured 0.96-1.00
    assert max(impact[1][1] for impact in errors.after) <= 0.05  # the second frame after each impact


def test_without_impact_handling_the_filter_smooths_through_the_impacts() -> None:
    """What the impact gate is for: the same walls lag by several times the straight runs' errors."""
    errors = _errors(0.6, impact_gate=0.0)
    worst_straight = max(p for p, _ in errors.straight)
    assert max(p for impact in errors.after for p, _ in impact[:2]) > 2 * worst_straight


def test_a_measurement_far_from_the_prediction_restarts_from_the_last_two() -> None:
    dt = 1 / 60
    kalman = ConstantVelocityFilter(acceleration_noise=3.0, measurement_noise=3e-4, initial_velocity_std=0.3, impact_gate=3.0)
    for i in range(60):
        assert not kalman.update(0.3 * i * dt, 0.0, dt)
    x = 0.3 * 59 * dt
    assert kalman.update(x - 0.1 * dt, 0.0, dt)  # reversed at the last frame's instant: 0.3 m/s to -0.1 m/s
    _, _, vx, _ = kalman.state()
    assert vx == pytest.approx(-0.1, abs=1e-9)  # the two measurements' velocity, not the old one
    assert not kalman.update(x - 0.2 * dt, 0.0, dt)  # which the next measurement confirms
    assert kalman.state()[2] == pytest.approx(-0.1, abs=1e-3)
