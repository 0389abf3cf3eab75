"""Frame pacing against wall time: on time, faster than real time, and when the process falls behind."""

from __future__ import annotations

import pytest

from lfo_sim_bridge.pacing import FramePacer

PERIOD_NS = 15_625_000  # 64 Hz: a power-of-two period keeps the wall-time arithmetic exact


def test_frames_fall_due_at_the_real_time_factor() -> None:
    pacer = FramePacer(frame_period_ns=PERIOD_NS, real_time_factor=2.0, start_wall_s=100.0)
    assert pacer.advance(100.0) == 0
    # Ticking every millisecond for half a wall second makes one simulated second at 2x.
    assert sum(pacer.advance(100.0 + ms / 1000) for ms in range(1, 501)) == 64
    assert pacer.sim_time_ns == 64 * PERIOD_NS
    assert pacer.achieved_factor(100.5) == pytest.approx(2.0, rel=1e-3)
    assert pacer.frames_given_up == 0


def test_a_process_that_falls_behind_catches_up_a_little_then_re_anchors() -> None:
    pacer = FramePacer(frame_period_ns=PERIOD_NS, real_time_factor=1.0, start_wall_s=0.0, max_lag_frames=10)
    assert pacer.advance(1.0) == 10  # 64 frames were due; at most 10 are made up at once
    assert pacer.frames_given_up == 54
    assert pacer.advance(1.0 + 1 / 64) == 1  # from here on time runs from the new anchor
    assert pacer.achieved_factor(1.0) < 1.0


@pytest.mark.parametrize(
    'kwargs',
    [{'frame_period_ns': 0}, {'real_time_factor': 0.0}, {'real_time_factor': float('nan')}, {'max_lag_frames': 0}],
)
def test_nonsense_settings_are_refused(kwargs: dict) -> None:
    settings = {'frame_period_ns': PERIOD_NS, 'real_time_factor': 1.0, 'start_wall_s': 0.0, **kwargs}
    with pytest.raises(ValueError):
        FramePacer(**settings)
