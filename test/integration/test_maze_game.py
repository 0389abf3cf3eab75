"""The maze cell's nodes on their own: a demonstrated game through the graph, and bad parameters."""

from __future__ import annotations

import itertools
from pathlib import Path

import pytest

from lfo_msgs_py import codecs, topics
from lfo_msgs_py.ros.qos import qos_profile
from lfo_msgs_py.values import GameEvent, GameEventKind
from support.cells import maze_cell
from support.ros_graph import GraphProbe, ProcessRunner, executable

pytestmark = pytest.mark.integration
CELL = executable('lfo_primitives_ros', 'cell')


def test_the_demonstrator_plays_a_game_through_the_graph(processes: ProcessRunner, probe: GraphProbe, tmp_path: Path) -> None:
    path = maze_cell(tmp_path, sim={'time_mode': 'synchronous', 'games': 1, 'start_delay_s': 2.0, 'seed': 4})
    processes.start([CELL, path], name='cell')
    events: list[GameEvent] = []
    intents: list[str] = []
    probe.node.create_subscription(topics.MAZE_GAME_EVENTS.msg_class(), topics.MAZE_GAME_EVENTS.name,
                                   lambda m: events.append(codecs.envelope_from_msg(m, GameEvent)),
                                   qos_profile(topics.MAZE_GAME_EVENTS))
    probe.node.create_subscription(topics.SIM_INTENT.msg_class(), topics.SIM_INTENT.name,
                                   lambda m: intents.append(m.data), qos_profile(topics.SIM_INTENT))
    assert probe.spin_until(lambda: any(e.kind is GameEventKind.GOAL for e in events), 120), events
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
        ('lfo_primitives_ros', 'maze_driver', [], "parameter 'port' is required"),
        ('lfo_primitives_ros', 'maze_driver', ['-p', 'port:=/tmp/x', '-p', 'max_tilt:=0.5'], "parameter 'max_tilt'"),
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
    ticks = [codecs.stamp_from_msg(m.clock) for m in probe.collect(topics.CLOCK, count=30, timeout=20)]
    steps = {round((b - a) / 1e6, 3) for a, b in itertools.pairwise(ticks)}
    assert steps == {16.667}, steps
