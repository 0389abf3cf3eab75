"""``hockey_sim`` as a process, with the real ``arm_driver``: what it does when the graph does not answer as it should.

In synchronous time nothing is simulated until the driver is enabled, so an enable request whose answer
never comes would hold the game forever. rmw_fastrtps drops a service's response when the client's
response reader is not yet discovered 100 ms after the request came, which a busy machine can make
happen: the test loses the first answer on purpose, through a relay between the simulator and the driver.
"""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml
from rclpy.callback_groups import ReentrantCallbackGroup
from rclpy.task import Future
from std_srvs.srv import Trigger

from lfo_msgs_py import codecs, topics
from lfo_msgs_py.ros.qos import qos_profile
from lfo_msgs_py.values import GameEvent, GameEventKind
from support.cells import SYNCHRONOUS_LINK_TIMEOUT_S
from support.devices import free_udp_port
from support.ros_graph import REPO_ROOT, GraphProbe, ProcessRunner, executable

pytestmark = pytest.mark.integration
CONFIG = REPO_ROOT / 'config' / 'hockey'


@pytest.mark.timeout(120)
def test_an_enable_answer_that_never_comes_is_asked_for_again_and_the_game_is_played(
        processes: ProcessRunner, probe: GraphProbe, tmp_path: Path) -> None:
    address = f'udp://127.0.0.1:{free_udp_port()}'
    overrides = tmp_path / 'overrides.yaml'
    overrides.write_text(yaml.safe_dump({
        'hockey_sim': {'ros__parameters': {
            'controller_address': address, 'time_mode': 'synchronous', 'publish_images': False, 'duration_s': 2.0,
            'arm_enable_service': '/relay/enable', 'arm_enable_answer_s': 1.0, 'progress_period_s': 0.0}},
        'arm_driver': {'ros__parameters': {'address': address, 'link_timeout_s': SYNCHRONOUS_LINK_TIMEOUT_S}}}))
    node = probe.node
    group = ReentrantCallbackGroup()  # the first request's callback waits while the second one is served
    driver = node.create_client(Trigger, '/arm_driver/enable', callback_group=group)
    asked_again: Future = Future()
    requests = 0

    async def relay(request: Trigger.Request, response: Trigger.Response) -> Trigger.Response:
        nonlocal requests
        requests += 1
        if requests == 1:
            await asked_again  # answered only once the simulator has asked again: too late, it is ignored
        else:
            asked_again.set_result(True)
        return await driver.call_async(request)

    node.create_service(Trigger, '/relay/enable', relay, callback_group=group)
    truth: list[GameEvent] = []
    spec = topics.SIM_HOCKEY_GAME_EVENTS
    node.create_subscription(spec.msg_class(), spec.name, lambda m: truth.append(codecs.envelope_from_msg(m, GameEvent)),
                             qos_profile(spec))
    processes.start([executable('lfo_primitives_ros', 'arm_driver'), '--ros-args', '--params-file',
                     CONFIG / 'arm_driver.yaml', '--params-file', overrides], name='arm_driver')
    sim = processes.start([executable('lfo_sim_bridge', 'hockey_sim'), '--ros-args', '--params-file', CONFIG / 'cell.yaml',
                           '--params-file', CONFIG / 'sim.yaml', '--params-file', overrides], name='hockey_sim')

    assert probe.spin_until(lambda: any(e.kind is GameEventKind.ENDED for e in truth), 90), sim.output()
    assert sim.wait(30) == 0, sim.output()
    assert requests == 2
    log = sim.output()
    assert 'no answer from /relay/enable in 1 s; asking again' in log, log
    assert log.count('arm enabled at') == 1, log
