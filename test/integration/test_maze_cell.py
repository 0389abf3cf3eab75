"""The simulated maze cell as separate processes: maze_sim, maze_driver and the graph around them.

Every test runs twice: with the motor board on its serial line (a pseudo terminal) and on the
network (UDP on 127.0.0.1), the driver's two device links.
"""

from __future__ import annotations

import math
import time
from collections.abc import Iterator

import pytest
from std_msgs.msg import Float64MultiArray, MultiArrayDimension
from std_srvs.srv import SetBool

from lfo_msgs_py import codecs, topics
from lfo_msgs_py.ros.qos import qos_profile
from support.cells import SYNCHRONOUS_LINK_TIMEOUT_S, maze_cell
from support.devices import free_udp_port
from support.ros_graph import GraphProbe, ProcessRunner, executable

pytestmark = pytest.mark.integration
CELL = executable('lfo_bringup', 'cell')
MAX_TILT = 0.06


@pytest.fixture(scope='module', params=['serial', 'udp'])
def agent_cell(request: pytest.FixtureRequest, tmp_path_factory: pytest.TempPathFactory) -> Iterator[GraphProbe]:
    """A levelled cell whose driver is in agent mode, nobody on the knobs, no images, in synchronous time,
    over each kind of device link (the board's serial line, and UDP as the humanoid's controller uses).

    Synchronous, so the driver answers every board period before the board moves on, however busy
    the machine: what the board does is the driver's doing, never a simulator that fell behind.
    """
    tmp_path = tmp_path_factory.mktemp('agent_cell')
    with ProcessRunner(log_dir=tmp_path) as runner, GraphProbe(runner.domain_id) as probe:
        sim: dict[str, object] = {'player': 'none', 'publish_images': False, 'time_mode': 'synchronous'}
        driver: dict[str, object] = {'mode': 'agent'}
        if request.param == 'udp':
            sim['link_path'] = driver['port'] = f'udp://127.0.0.1:{free_udp_port()}'
        path = maze_cell(tmp_path, sim=sim, driver=driver)
        cell = runner.start([CELL, path], name='cell')
        probe.collect(topics.MAZE_JOINT_STATES, timeout=60)  # published once the board is levelled
        cell.wait_for_output('mode agent', timeout=60)
        yield probe


def _command(x: float, y: float, length: int = 2) -> Float64MultiArray:
    return Float64MultiArray(layout=_LAYOUT, data=[x, y, 0.0][:length])


_LAYOUT = Float64MultiArray().layout
_LAYOUT.dim = [MultiArrayDimension(label='board_tilt', size=2, stride=2)]


def _drive(probe: GraphProbe, commands: list[Float64MultiArray], *, rate_hz: float, samples: int = 1) -> list[float]:
    """Publish the commands at ``rate_hz``; every true board tilt seen meanwhile on /sim/board, at least ``samples``."""
    publisher = probe.node.create_publisher(Float64MultiArray, topics.MAZE_TILT_COMMANDS.name,
                                            qos_profile(topics.MAZE_TILT_COMMANDS))
    tilts: list[float] = []
    board = probe.node.create_subscription(
        topics.SIM_BOARD.msg_class(), topics.SIM_BOARD.name,
        lambda msg: tilts.append(max(abs(p) for p in msg.position)), qos_profile(topics.SIM_BOARD))
    try:
        assert probe.spin_until(lambda: publisher.get_subscription_count() > 0, 20)
        for command in commands:
            publisher.publish(command)
            probe.spin_until(lambda: False, 1 / rate_hz)
        assert probe.spin_until(lambda: len(tilts) >= samples, 60), f'{len(tilts)} of {samples} board states'
        return tilts
    finally:
        probe.node.destroy_publisher(publisher)
        probe.node.destroy_subscription(board)


def test_the_board_follows_tilt_commands_through_the_driver(agent_cell: GraphProbe) -> None:
    _drive(agent_cell, [_command(0.03, -0.02)] * 75, rate_hz=50)
    [measured] = agent_cell.collect(topics.MAZE_JOINT_STATES)
    [truth] = agent_cell.collect(topics.SIM_BOARD)
    assert codecs.board_tilt_from_msg(measured).x == pytest.approx(0.03, abs=5e-4)
    assert codecs.board_tilt_from_msg(truth).y == pytest.approx(-0.02, abs=1e-3)


def test_fuzzed_commands_over_ros_never_break_the_tilt_limit(agent_cell: GraphProbe) -> None:
    bad = [_command(math.nan, 0.0), _command(0.0, math.inf), _command(1e6, -1e6), _command(0.01, 0.01, length=3),
           _command(0.01, 0.0, length=1), _command(0.2, 0.0)]
    good = [_command(0.058, -0.058), _command(-0.058, 0.058)]
    commands = [bad[i % len(bad)] if i % 3 else good[(i // 3) % 2] for i in range(600)]
    before = int(agent_cell.diagnostic('maze_driver: board')['rejected_commands'])
    tilts = _drive(agent_cell, commands, rate_hz=200, samples=300)
    assert max(tilts) <= MAX_TILT
    # Commands are keep-last-1: a busy driver takes the newest, so not every bad one reaches it; none goes uncounted.
    rejected = int(agent_cell.diagnostic('maze_driver: board')['rejected_commands']) - before
    assert 0 < rejected <= 400


def test_a_dropped_link_is_reported_and_recovers_without_a_restart(agent_cell: GraphProbe) -> None:
    client = agent_cell.node.create_client(SetBool, '/maze_sim/set_link_connected')

    def call(connected: bool) -> None:
        assert client.wait_for_service(timeout_sec=20)
        future = client.call_async(SetBool.Request(data=connected))
        assert agent_cell.spin_until(future.done, 20) and future.result().success

    call(False)
    deadline = time.monotonic() + SYNCHRONOUS_LINK_TIMEOUT_S + 30
    while (link := agent_cell.diagnostic('maze_driver: link'))['level'] != b'\x02':
        assert time.monotonic() < deadline, link['message']
    assert 'motors off' in link['message']
    call(True)
    deadline = time.monotonic() + 30
    while (link := agent_cell.diagnostic('maze_driver: link'))['level'] != b'\x00':
        assert time.monotonic() < deadline, link['message']
    assert agent_cell.collect(topics.MAZE_JOINT_STATES, timeout=20)
    assert agent_cell.diagnostic('maze_driver: board')['mode'] == 'hold'  # nothing moves until asked again
