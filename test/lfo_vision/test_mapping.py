"""The surface's mapping between calibration refreshes at the maze's shipped 20 Hz, as the board turns and while it is still."""

from __future__ import annotations

import math

import pytest

from lfo_vision import calibration, tracker

from .conftest import rms
from .tilting import run_into_walls


def _as_before(monkeypatch: pytest.MonkeyPatch) -> None:
    """The tracker with no marker watched between refreshes: their mapping until the next, started or not."""
    monkeypatch.setattr(calibration, 'MIN_WATCHED_PX', math.inf)
    monkeypatch.setattr(tracker, 'OFF_PX', math.inf)


def _positions(errors: list[tuple[float, float]]) -> list[float]:
    return [p for p, _ in errors]


@pytest.mark.parametrize('skip', [0, 1, 2], ids=['refreshes-at-0', 'at-1', 'at-2'])
def test_while_the_board_turns_at_the_drivers_rate_the_shipped_refresh_tracks_as_if_it_calibrated_every_image(skip) -> None:
    errors = run_into_walls(0.3, skip=skip)  # the shipped calibration_period_s: a refresh every third image
    straight = _positions(errors.straight)
    assert max(straight) <= 0.0003  # measured 0.20 mm at each phase (0.16 calibrating every image)
    assert rms(straight) <= 0.0001  # 0.079 mm (0.075)
    # As the board stops turning the mapping is moved on no further than it went: 0.16 mm (0.15), where
    # the last two refreshes' rate carried on in time overshoots by up to 0.7 mm.
    assert max(_positions(errors.stopped)) <= 0.0003
    assert max(p for impact in errors.after for p, _ in impact[:2]) <= 0.0003  # 0.16 mm (0.16)


def test_the_last_refreshs_mapping_lags_a_turning_board_by_a_millimetre(monkeypatch: pytest.MonkeyPatch) -> None:
    """What it is for: the mapping of a refresh up to two images old, as the tracker had it before."""
    _as_before(monkeypatch)
    assert max(_positions(run_into_walls(0.3).straight)) > 0.0008  # measured 1.18 mm


def test_on_a_still_board_the_mapping_between_refreshes_is_the_last_refresh(monkeypatch: pytest.MonkeyPatch) -> None:
    still = run_into_walls(0.6, tilts=((0.03, 0.04),), start=(0.03, 0.04), frames=240)
    _as_before(monkeypatch)
    assert still == run_into_walls(0.6, tilts=((0.03, 0.04),), start=(0.03, 0.04), frames=240)
