"""Pacing simulated frames against wall time, shared by every simulated cell.

A simulated cell advances in fixed frames (1/60 s for a 60 Hz camera). In real-time mode frame k is
due at wall time ``start + k * period / real_time_factor``. When the process falls behind (a slow
machine, a debugger), the pacer lets it catch up by at most ``max_lag_frames`` and then re-anchors:
simulated time runs slower than asked for a moment instead of bursting hundreds of frames, and the
number of frames given up is counted so diagnostics can say the factor was not met.
"""

from __future__ import annotations

__all__ = ['FramePacer']


class FramePacer:
    """Counts the frames due at a given wall time; plain arithmetic, no clock of its own."""

    def __init__(
        self,
        *,
        frame_period_ns: int,
        real_time_factor: float,
        start_wall_s: float,
        max_lag_frames: int = 10,
    ) -> None:
        if frame_period_ns <= 0:
            raise ValueError(f'frame_period_ns must be positive, got {frame_period_ns}')
        if not real_time_factor > 0.0:
            raise ValueError(f'real_time_factor must be positive, got {real_time_factor}')
        if max_lag_frames < 1:
            raise ValueError(f'max_lag_frames must be at least 1, got {max_lag_frames}')
        self._period_ns = frame_period_ns
        self._wall_period_s = frame_period_ns / 1e9 / real_time_factor
        self._max_lag = max_lag_frames
        self._start_wall_s = start_wall_s
        self._anchor_wall_s = start_wall_s
        self._anchor_frame = 0
        self.frame = 0
        self.frames_given_up = 0

    @property
    def sim_time_ns(self) -> int:
        """Simulated time at the current frame."""
        return self.frame * self._period_ns

    def advance(self, wall_s: float) -> int:
        """Advance to the last frame due at ``wall_s`` and return how many frames that was."""
        due_frame = self._anchor_frame + int((wall_s - self._anchor_wall_s) / self._wall_period_s)
        steps = due_frame - self.frame
        if steps <= 0:
            return 0
        if steps > self._max_lag:
            self.frames_given_up += steps - self._max_lag
            steps = self._max_lag
            self._anchor_frame = self.frame + steps
            self._anchor_wall_s = wall_s
        self.frame += steps
        return steps

    def achieved_factor(self, wall_s: float) -> float:
        """Simulated seconds per wall second since the start."""
        elapsed = wall_s - self._start_wall_s
        return self.sim_time_ns / 1e9 / elapsed if elapsed > 0 else 0.0
