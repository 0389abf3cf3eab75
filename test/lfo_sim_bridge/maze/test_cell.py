"""The simulated cell in lockstep with its driver: only the first answer to each STATUS frame acts."""

from __future__ import annotations

from lfo_primitives_ros.devices.framing import FrameDecoder
from lfo_primitives_ros.maze.board_protocol import BOARD_FORMAT
from lfo_primitives_ros.maze.driver import DriverParams, MazeDriverCore, Mode
from lfo_sim_bridge.maze.cell import CellParams, SimulatedMazeCell
from support.primitives import LAYOUT


def _lockstep(*, resent: bool) -> tuple[list[tuple[float, float]], SimulatedMazeCell]:
    """Level the board, then command a tilt; the true tilt after every period.

    ``resent``: every frame reaches the driver twice (a simulator sending it again while it waits)
    and the last period's answer arrives once more before this period's, as a late copy would.
    """
    cell = SimulatedMazeCell(LAYOUT, CellParams(), seed=3)
    driver = MazeDriverCore(DriverParams())
    decoder = FrameDecoder(BOARD_FORMAT)
    tilts = []
    previous = b''
    for period in range(900):
        data, _ = cell.step()
        if period == 1:
            driver.start_levelling()
        if period == 600:
            assert driver.set_mode(Mode.AGENT) is None
            assert driver.command_tilt(0.03, -0.02) is None
        [status] = decoder.feed(data)
        answer = driver.on_status(status)
        if resent:
            assert not cell.receive_answer(previous)
            [copy] = decoder.feed(data)
            assert cell.receive_answer(answer + driver.on_status(copy))
        else:
            assert cell.receive_answer(answer)
        previous = answer
        tilts.append(cell.board.tilt)
    return tilts, cell


def test_frames_sent_again_and_late_answers_change_nothing_the_board_does() -> None:
    once, _ = _lockstep(resent=False)
    twice, cell = _lockstep(resent=True)
    assert max(abs(x) for x in once[-1]) > 0.015  # levelled, then moved: the answers did act
    assert twice == once
    assert cell.stale_answers == 2 * 900 - 1


def test_the_cell_waits_for_the_answer_to_its_last_frame() -> None:
    cell = SimulatedMazeCell(LAYOUT, CellParams(), seed=3)
    driver = MazeDriverCore(DriverParams())
    decoder = FrameDecoder(BOARD_FORMAT)
    [first] = decoder.feed(cell.step()[0])
    answer = driver.on_status(first)
    [second] = decoder.feed(cell.step()[0])
    assert not cell.receive_answer(b'')
    assert not cell.receive_answer(answer)  # answers the first frame, not the one out now
    assert cell.receive_answer(driver.on_status(second))
