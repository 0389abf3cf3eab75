"""sim_clock as a separate process: simulated time at the asked rate, health, bad parameters, clean stop."""

from __future__ import annotations

import itertools
import signal

import pytest

from lfo_msgs_py.codecs import stamp_from_msg
from lfo_msgs_py.topics import CLOCK, DIAGNOSTICS
from support.ros_graph import GraphProbe, ProcessRunner, executable

pytestmark = pytest.mark.integration
SIM_CLOCK = executable('lfo_sim_bridge', 'sim_clock')


def test_clock_runs_at_the_requested_real_time_factor(processes: ProcessRunner, probe: GraphProbe) -> None:
    """At the factor, or, on a machine too busy for it, slower and saying so: never faster, never silently slow."""
    node = processes.start([SIM_CLOCK, '--ros-args', '-p', 'real_time_factor:=4.0', '-p', 'rate_hz:=100.0'],
                           name='sim_clock')
    probe.collect(CLOCK)
    before = probe.diagnostic('sim_clock: clock')
    samples = probe.record(CLOCK, seconds=3.0)
    after = probe.diagnostic('sim_clock: clock')
    (wall_0, first), (wall_1, last) = samples[0], samples[-1]
    factor = (stamp_from_msg(last.clock) - stamp_from_msg(first.clock)) / 1e9 / (wall_1 - wall_0)
    if int(after['frames_given_up']) == int(before['frames_given_up']):
        assert factor == pytest.approx(4.0, rel=0.1)
    else:
        assert factor < 4.4 and after['level'] == b'\x01', after
    steps = {stamp_from_msg(b.clock) - stamp_from_msg(a.clock) for (_, a), (_, b) in itertools.pairwise(samples)}
    assert min(steps) > 0 and all(step % 10_000_000 == 0 for step in steps)  # whole 100 Hz frames, forwards
    node.signal(signal.SIGTERM)
    assert node.wait(10) == 0


def test_health_is_reported_on_diagnostics(processes: ProcessRunner, probe: GraphProbe) -> None:
    processes.start([SIM_CLOCK], name='sim_clock')
    statuses = [s for array in probe.collect(DIAGNOSTICS, count=2) for s in array.status]
    assert {s.name for s in statuses} == {'sim_clock: clock'}
    latest = statuses[-1]
    assert latest.level == b'\x00', latest.message
    assert {kv.key for kv in latest.values} == {'sim_time_s', 'real_time_factor', 'frames_given_up'}


@pytest.mark.parametrize(
    ('argument', 'reason'),
    [
        ('rate_hz:=5000.0', "parameter 'rate_hz'"),
        ('rate_hz:=fast', "parameter 'rate_hz'"),
        ('real_time_factor:=0.0', "parameter 'real_time_factor'"),
    ],
)
def test_a_bad_parameter_stops_the_node_with_its_name(processes: ProcessRunner, argument: str, reason: str) -> None:
    code, output = processes.run([SIM_CLOCK, '--ros-args', '-p', argument], name='sim_clock')
    assert code == 2
    assert 'cannot start' in output and reason in output
    assert 'Traceback' not in output


def test_sigint_stops_the_node_cleanly(processes: ProcessRunner, probe: GraphProbe) -> None:
    node = processes.start([SIM_CLOCK], name='sim_clock')
    probe.collect(CLOCK)
    node.signal(signal.SIGINT)
    assert node.wait(10) == 0
    assert 'Traceback' not in node.output()
