"""The maze cell's nodes on their own: a demonstrated game through the graph, bad parameters, simulation options."""

from __future__ import annotations

import itertools
import time
from pathlib import Path

import pytest
import serial
from std_srvs.srv import SetBool

from lfo_msgs_py import codecs, topics
from lfo_msgs_py.ros.endpoints import envelope_subscription, subscription
from lfo_msgs_py.ros.qos import qos_profile
from lfo_msgs_py.values import GameEvent, GameEventKind
from lfo_primitives_ros.devices.framing import FrameDecoder
from lfo_primitives_ros.maze.board_protocol import BOARD_FORMAT, BoardCommand, BoardStatus, encode_command
from support.cells import maze_cell
from support.ros_graph import GraphProbe, ProcessRunner, executable

pytestmark = pytest.mark.integration
CELL = executable('lfo_bringup', 'cell')


@pytest.mark.timeout(900)
def test_the_demonstrator_plays_a_game_through_the_graph(processes: ProcessRunner, probe: GraphProbe, tmp_path: Path) -> None:
    """In synchronous time, so the game is the seed's whatever the load; it takes as long as a busy machine needs.

    No images: the demonstrator plays from the simulator's truth, and rendering would only slow the game down;
    so no vision and no referee either: the game is followed as the simulator judges it (``/sim/maze/game_events``).
    """
    path = maze_cell(tmp_path, sim={'time_mode': 'synchronous', 'games': 1, 'start_delay_s': 2.0, 'seed': 4,
                                    'publish_images': False})
    cell = processes.start([CELL, path], name='cell')
    events: list[GameEvent] = []
    intents: list[str] = []
    probe.node.create_subscription(topics.SIM_GAME_EVENTS.msg_class(), topics.SIM_GAME_EVENTS.name,
                                   lambda m: events.append(codecs.envelope_from_msg(m, GameEvent)),
                                   qos_profile(topics.SIM_GAME_EVENTS))
    probe.node.create_subscription(topics.SIM_INTENT.msg_class(), topics.SIM_INTENT.name,
                                   lambda m: intents.append(m.data), qos_profile(topics.SIM_INTENT))

    def scored() -> bool:
        return any(e.kind is GameEventKind.GOAL for e in events)

    assert probe.spin_until(lambda: scored() or cell.failed(), 840) and scored(), (cell.popen.poll(), events)
    kinds = [e.kind for e in events]
    assert kinds[0] is GameEventKind.STARTED and GameEventKind.FELL not in kinds
    assert 20e9 <= events[-1].stamp_ns - events[0].stamp_ns <= 40e9
    assert len(intents) >= 5


@pytest.mark.parametrize(
    ('package', 'name', 'arguments', 'reason'),
    [
        ('lfo_sim_bridge', 'maze_sim', ['-p', 'layout:=/nonexistent.yaml'], "parameter 'layout': cannot read layout"),
        ('lfo_sim_bridge', 'maze_sim', ['-p', 'camera_rate_hz:=50.0'], "parameter 'camera_rate_hz'"),
        ('lfo_sim_bridge', 'maze_sim', ['-p', 'clock_rate_hz:=50.0'], "parameter 'clock_rate_hz': 50.0 Hz does not divide"),
        ('lfo_sim_bridge', 'maze_sim', ['-p', 'link_path:=udp://192.0.2.1:9000'], "parameter 'link_path': an emulated"),
        ('lfo_primitives_ros', 'maze_driver', [], "parameter 'port' is required"),
        ('lfo_primitives_ros', 'maze_driver', ['-p', 'port:=/tmp/x', '-p', 'max_tilt:=0.5'], "parameter 'max_tilt'"),
        ('lfo_primitives_ros', 'maze_driver', ['-p', 'port:=udp://127.0.0.1'], "parameter 'port': 'udp://127.0.0.1' is not"),
    ],
)
def test_bad_parameters_stop_the_maze_nodes_naming_them(
    processes: ProcessRunner, package: str, name: str, arguments: list[str], reason: str
) -> None:
    code, output = processes.run([executable(package, name), '--ros-args', *arguments], name=name)
    assert code == 2
    assert reason in output
    assert 'Traceback' not in output


def test_the_simulated_clock_can_tick_with_each_camera_frame(processes: ProcessRunner, probe: GraphProbe,
                                                             tmp_path: Path) -> None:
    """``clock_rate_hz`` thins /clock (every use_sim_time node pays for each one) without slowing the sim."""
    processes.start([executable('lfo_sim_bridge', 'maze_sim'), '--ros-args', '-p', 'clock_rate_hz:=60.0', '-p',
                     'publish_images:=false', '-p', f'link_path:={tmp_path / "board"}'], name='maze_sim')
    ticks = [codecs.stamp_from_msg(m.clock) for m in probe.collect(topics.CLOCK, count=30, timeout=60)]
    # Every tick is whole camera periods after the last (a keep-last-1 topic may drop one under load, and a busy
    # simulator gives frames up), never a board period; and one tick per frame, as consecutive ticks show.
    periods = [(b - a) / (1e9 / 60) for a, b in itertools.pairwise(ticks)]
    assert all(abs(p - round(p)) < 1e-3 and p >= 1 - 1e-3 for p in periods), periods
    assert min(round(p) for p in periods) == 1, periods


def test_the_first_game_waits_for_the_awaited_nodes(processes: ProcessRunner, probe: GraphProbe, tmp_path: Path) -> None:
    """However long the agent takes to start, its first game starts only once it listens, the start delay after."""
    started: list[GameEvent] = []
    ticks: list[int] = []
    envelope_subscription(probe.node, topics.SIM_GAME_EVENTS, GameEvent, started.append)
    subscription(probe.node, topics.CLOCK, lambda m: ticks.append(codecs.stamp_from_msg(m.clock)))
    sim = processes.start([executable('lfo_sim_bridge', 'maze_sim'), '--ros-args', '-p', 'publish_images:=false',
                           '-p', f'link_path:={tmp_path / "board"}', '-p', 'start_delay_s:=1.0',
                           '-p', 'await_nodes:=[scene_markers]'], name='maze_sim')
    assert probe.spin_until(lambda: ticks and ticks[-1] > 5e9, 60), ticks[-1:]
    assert started == [], started  # five simulated seconds, five times the start delay: no game without its agent
    markers = processes.start([executable('lfo_primitives_ros', 'scene_markers')], name='scene_markers')
    assert probe.spin_until(lambda: bool(started), 60), markers.output()[-2000:]
    assert started[0].kind is GameEventKind.STARTED and started[0].stamp_ns >= 6e9, started
    assert '1 awaited node(s) up after' in sim.wait_for_output('awaited node(s) up')
    assert 'the first game waits for scene_markers' in sim.output()


class _HandDriver:
    """The driver's side of the motor board link, answered (or not) by the test."""

    def __init__(self, path: Path) -> None:
        deadline = time.monotonic() + 60
        while not path.exists():
            assert time.monotonic() < deadline, f'no motor board at {path}'
            time.sleep(0.05)
        self._link = serial.Serial(str(path), timeout=0.05)
        self._decoder = FrameDecoder(BOARD_FORMAT)

    def statuses(self) -> list[BoardStatus]:
        """Every STATUS frame received since the last call (waits up to 0.05 s for one)."""
        return [f for f in self._decoder.feed(self._link.read(max(1, self._link.in_waiting))) if isinstance(f, BoardStatus)]

    def answer(self, status: BoardStatus) -> None:
        self._link.write(encode_command(BoardCommand(status.seq, False, 0.0, 0.0)))

    def close(self) -> None:
        self._link.close()


def test_a_synchronous_simulator_never_steps_without_the_drivers_answer(processes: ProcessRunner, probe: GraphProbe,
                                                                       tmp_path: Path) -> None:
    """However long the driver takes, simulated time waits for it; the stall is reported, and play goes on after it."""
    link = tmp_path / 'board'
    sim = processes.start([executable('lfo_sim_bridge', 'maze_sim'), '--ros-args', '-p', 'time_mode:=synchronous',
                           '-p', 'publish_images:=false', '-p', 'sync_stall_s:=0.2', '-p', f'link_path:={link}'],
                          name='maze_sim')
    driver = _HandDriver(link)
    try:
        answered: list[int] = []
        while len(answered) < 50:  # the first frames were sent before the port was open: they come again
            for status in driver.statuses():
                assert status.seq in (len(answered), len(answered) - 1), (status.seq, answered[-3:])
                if status.seq == len(answered):
                    driver.answer(status)
                    answered.append(status.seq)
        # The driver stops answering: the frame out comes again and again, and simulated time stands still.
        first = probe.diagnostic('maze_sim: simulation', timeout=20)
        second = probe.diagnostic('maze_sim: simulation', timeout=20)
        assert second['level'] == b'\x01' and 'stands still' in second['message'], second
        assert first['sim_time_s'] == second['sim_time_s'] == f'{51 / 240:.3f}', (first, second)  # frame 50 is period 51's
        waiting = driver.statuses()
        assert waiting and {s.seq for s in waiting} == {50}, [s.seq for s in waiting]
        driver.answer(waiting[0])
        driver.answer(waiting[0])  # answered twice, and once more an old frame: neither acts
        driver.answer(waiting[-2] if len(waiting) > 1 else waiting[0])
        deadline = time.monotonic() + 20
        arrived: list[int] = []
        while not set(arrived) - {50}:  # copies of frame 50 may still have been on their way
            assert time.monotonic() < deadline, 'no frame after the answer'
            arrived += [s.seq for s in driver.statuses()]
        assert next(seq for seq in arrived if seq != 50) == 51, arrived
    finally:
        driver.close()
    sim.wait_for_output('the driver answered after', timeout=20)
    assert 'the driver has not answered STATUS frame 50' in sim.output()
    deadline = time.monotonic() + 20
    while int((health := probe.diagnostic('maze_sim: simulation'))['stale_answers']) < 2:
        assert time.monotonic() < deadline, health
    assert int(health['driver_stalls']) >= 1, health  # and one more since: the hand driver answers no more


def test_a_simulated_cell_may_resume_its_mode_after_a_dropped_link(processes: ProcessRunner, probe: GraphProbe,
                                                                   tmp_path) -> None:
    """``resume_mode_after_link_loss`` (simulation only): after the link is back, levelled and in agent mode again,
    even when the link dropped while the board was levelling."""
    path = maze_cell(tmp_path, sim={'player': 'none', 'publish_images': False},
                     driver={'mode': 'agent', 'resume_mode_after_link_loss': True})
    cell = processes.start([CELL, path], name='cell')
    client = probe.node.create_client(SetBool, '/maze_sim/set_link_connected')
    assert client.wait_for_service(timeout_sec=60)
    cell.wait_for_output('levelling the board', timeout=60)
    # A link dropped before the board first answered is a board not there yet, not a link lost (on a busy
    # machine the first status frame may come after levelling was asked for).
    cell.wait_for_output('motor board answering', timeout=60)
    for connected in (False, True):
        future = client.call_async(SetBool.Request(data=connected))
        assert probe.spin_until(future.done, 5) and future.result().success
        if not connected:
            cell.wait_for_output('agent again once it is back', timeout=30)
    deadline = time.monotonic() + 60
    while (board := probe.diagnostic('maze_driver: board'))['mode'] != 'agent':
        assert time.monotonic() < deadline, board
