"""The maze driver's promises, checked against the simulated board it drives over the real protocol."""

from __future__ import annotations

import math

import numpy as np
import pytest

from lfo_primitives_ros.devices.framing import FrameDecoder
from lfo_primitives_ros.maze.board_protocol import BOARD_FORMAT
from lfo_primitives_ros.maze.driver import DriverParams, DriverState, Mode
from lfo_primitives_ros.maze.layout import load_layout
from lfo_sim_bridge.maze.in_process import InProcessMaze
from support.ros_graph import REPO_ROOT

LAYOUT = load_layout(REPO_ROOT / 'config' / 'maze' / 'layouts' / 'serpentine.yaml')
LIMITS = DriverParams()


def _levelled(seed: int = 0) -> InProcessMaze:
    maze = InProcessMaze(LAYOUT, seed=seed)
    maze.level()
    return maze


@pytest.mark.parametrize('seed', range(5))
def test_levelling_finds_true_level_and_zeroes_the_encoders_there(seed: int) -> None:
    maze = InProcessMaze(LAYOUT, seed=seed)
    assert max(abs(t) for t in maze.cell.board.tilt) > 1e-3 or seed  # the board starts off level
    maze.level(timeout_s=10)
    assert maze.driver.state is DriverState.READY
    assert max(abs(t) for t in maze.cell.board.tilt) < 5e-4
    assert max(abs(t) for t in maze.driver.tilt) < 1e-4


def test_nothing_moves_before_levelling() -> None:
    maze = InProcessMaze(LAYOUT, seed=3)
    before = maze.cell.board.tilt
    assert 'level it first' in maze.driver.set_mode(Mode.TELEOP)
    assert 'level it first' in maze.driver.set_mode(Mode.AGENT)
    maze.cell.board.knobs = [0.3, -0.3]
    for _ in range(240):
        maze.driver.command_tilt(0.03, 0.03)
        maze.step()
    assert maze.cell.board.tilt == before
    assert not maze.cell.board.enabled


def test_the_tilt_follows_commands_in_agent_mode() -> None:
    maze = _levelled()
    maze.set_mode(Mode.AGENT)
    for _ in range(120):  # 0.5 s of commands at the board's rate
        assert maze.driver.command_tilt(0.03, -0.02) is None
        maze.step()
    assert maze.cell.board.tilt == pytest.approx((0.03, -0.02), abs=5e-4)


def test_the_knobs_drive_the_board_in_teleop_mode() -> None:
    maze = _levelled()
    maze.set_mode(Mode.TELEOP)
    maze.cell.board.knobs = [0.2, -0.1]
    maze.run_until(lambda: False, timeout_s=0.5)
    assert maze.cell.board.tilt == pytest.approx((0.2 * LIMITS.knob_ratio, -0.1 * LIMITS.knob_ratio), abs=5e-4)


def test_ten_thousand_fuzzed_commands_never_break_a_limit() -> None:
    maze = _levelled(seed=7)
    maze.set_mode(Mode.AGENT)
    rng = np.random.default_rng(7)
    specials = [math.nan, math.inf, -math.inf, 1e9, -1e9, 0.061, -0.0601, 1e-300]
    rejected = worst_tilt = worst_rate = 0.0
    for i in range(10_000):
        kind = i % 4
        if kind == 0:
            x, y = rng.uniform(-0.06, 0.06, 2)  # valid, jumping anywhere in range
        elif kind == 1:
            x, y = rng.choice(specials), rng.uniform(-0.06, 0.06)
        elif kind == 2:
            x, y = rng.normal(0, 0.2, 2)  # often beyond the limit
        else:
            x, y = (0.06, -0.06) if i % 8 == 3 else (-0.06, 0.06)  # bang-bang across the full range
        rejected += maze.driver.command_tilt(float(x), float(y)) is not None
        for _ in range(int(rng.integers(1, 13))):  # each command stands for 4-50 ms
            maze.step()
            worst_tilt = max(worst_tilt, *(abs(t) for t in maze.cell.board.tilt))
            worst_rate = max(worst_rate, *(abs(r) for r in maze.cell.board.tilt_rate))
    assert worst_tilt <= LIMITS.max_tilt
    assert worst_rate <= LIMITS.max_rate
    assert rejected == maze.driver.rejected_commands > 2500
    assert worst_tilt > 0.055 and worst_rate > 0.45  # the fuzz really drove the board to its limits


def test_no_command_for_100_ms_holds_the_board() -> None:
    maze = _levelled()
    maze.set_mode(Mode.AGENT)
    for _ in range(60):
        maze.driver.command_tilt(0.04, 0.0)
        maze.step()
    silent_from = maze.time_s
    maze.run_until(lambda: maze.driver.holding_for_timeout, timeout_s=1.0)
    assert maze.time_s - silent_from <= LIMITS.command_timeout_s + maze.cell.period_s
    held = maze.cell.board.tilt
    maze.run_until(lambda: False, timeout_s=0.5)
    assert maze.cell.board.tilt == pytest.approx(held, abs=3e-3)  # stops where it was going, no further
    assert max(abs(r) for r in maze.cell.board.tilt_rate) < 1e-3
    assert maze.driver.watchdog_holds == 1
    assert maze.driver.command_tilt(0.0, 0.0) is None  # a new command releases the hold
    maze.step()
    assert not maze.driver.holding_for_timeout


def test_a_lost_link_disables_the_motors_and_comes_back_in_hold() -> None:
    maze = _levelled()
    maze.set_mode(Mode.AGENT)
    maze.driver.command_tilt(0.04, 0.0)
    maze.step()
    maze.driver.link_lost()
    for _ in range(60):  # the cable is out: the board hears nothing, its watchdog stops the motors
        maze.cell.step()
    assert maze.cell.board.watchdog_tripped
    assert maze.cell.board.tilt_rate == pytest.approx((0.0, 0.0), abs=1e-3)  # coasting to rest
    maze.step()  # frames again: the driver resumes in hold, still levelled
    assert (maze.driver.state, maze.driver.mode) == (DriverState.READY, Mode.HOLD)


def test_a_board_that_lost_its_zero_must_be_levelled_again() -> None:
    maze = _levelled()
    maze.set_mode(Mode.TELEOP)
    maze.cell.board.zeroed = False  # the board was power-cycled
    maze.step()
    assert maze.driver.state is DriverState.UNLEVELLED
    assert maze.driver.mode is Mode.HOLD
    assert 'level it again' in maze.driver.fault


@pytest.mark.parametrize('late_periods', [3, 11])
def test_answers_late_by_up_to_the_boards_watchdog_never_take_the_board_past_its_limit(late_periods: int) -> None:
    """A slow link or a busy host: every answer reaches the board late (11 periods: 46 ms, inside its
    watchdog), so it acts on efforts computed for where it was, full-range steps driving it at full speed."""
    maze = _levelled()
    maze.set_mode(Mode.AGENT)
    decoder = FrameDecoder(BOARD_FORMAT)
    in_flight: list[tuple[int, bytes]] = []
    worst = 0.0
    for period in range(240 * 8):
        target = LIMITS.max_tilt - 0.001 if (period // 120) % 2 else -(LIMITS.max_tilt - 0.001)
        assert maze.driver.command_tilt(target, -target) is None
        data, _ = maze.cell.step()
        in_flight += [(period + late_periods, maze.driver.on_status(status)) for status in decoder.feed(data)]
        while in_flight and in_flight[0][0] <= period:
            maze.cell.receive(in_flight.pop(0)[1])
        worst = max(worst, *(abs(t) for t in maze.cell.board.tilt))
    assert worst <= LIMITS.max_tilt
    assert worst > LIMITS.max_tilt - 0.005  # it did drive up to the limits
