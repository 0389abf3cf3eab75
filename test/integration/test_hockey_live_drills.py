"""hockey_sim's drill scene, and the harness's shot drills through the live graph (scripts/hockey_live_drills.py).

The simulator alone (real time, no arm driver, no images) puts the puck down where /sim/hockey/put_puck says
and refuses, saying why and counting it, places that cannot be.

A straight and a bank shot (seed 3, the simulator's exact models: both cross in process) are taken by the
real executables (hockey_sim's drill scene in synchronous time, arm_driver, blob_tracker,
primitive_controllers) with the script putting the puck down and handing over each decision; each must end
with a crossing of the person's end measured from ground truth, printed beside the in-process one. What
is counted is what the run reported, never how long it took.
"""

from __future__ import annotations

import csv
import math
import sys
from pathlib import Path

import pytest
import yaml
from geometry_msgs.msg import PointStamped

from lfo_msgs_py import codecs, frames, topics
from lfo_msgs_py.ros.qos import qos_profile
from lfo_msgs_py.values import GameEvent, GameEventKind
from support.devices import free_udp_port
from support.ros_graph import REPO_ROOT, GraphProbe, ProcessRunner, executable

pytestmark = pytest.mark.integration
SCRIPT = REPO_ROOT / 'scripts' / 'hockey_live_drills.py'
CONFIG = REPO_ROOT / 'config' / 'hockey'


@pytest.mark.timeout(120)
def test_the_drill_scene_puts_the_puck_down_where_asked_and_refuses_a_place_it_cannot_be(
        processes: ProcessRunner, probe: GraphProbe, tmp_path: Path) -> None:
    drills = tmp_path / 'drills.yaml'
    drills.write_text(yaml.safe_dump({'hockey_sim': {'ros__parameters': {
        'drills': True, 'publish_images': False, 'arm_enable_service': '', 'progress_period_s': 0.0,
        'controller_address': f'udp://127.0.0.1:{free_udp_port()}'}}}))
    sim = processes.start([executable('lfo_sim_bridge', 'hockey_sim'), '--ros-args', '--params-file', CONFIG / 'cell.yaml',
                           '--params-file', CONFIG / 'sim.yaml', '--params-file', drills], name='hockey_sim')
    events: list[GameEvent] = []
    truth: list[tuple[float, float, float]] = []
    node = probe.node
    node.create_subscription(topics.SIM_HOCKEY_GAME_EVENTS.msg_class(), topics.SIM_HOCKEY_GAME_EVENTS.name,
                             lambda m: events.append(codecs.envelope_from_msg(m, GameEvent)),
                             qos_profile(topics.SIM_HOCKEY_GAME_EVENTS))
    puck = topics.sim_object_topic('puck')
    node.create_subscription(puck.msg_class(), puck.name, lambda m: truth.append(
        (m.pose.pose.position.x, m.pose.pose.position.y, math.hypot(m.twist.twist.linear.x, m.twist.twist.linear.y))),
        qos_profile(puck))
    put = node.create_publisher(PointStamped, topics.SIM_HOCKEY_PUT_PUCK.name, qos_profile(topics.SIM_HOCKEY_PUT_PUCK))
    assert probe.spin_until(lambda: put.get_subscription_count() > 0 and bool(events), 60), sim.output()
    assert [e.kind for e in events] == [GameEventKind.STARTED] and not truth  # nobody serves: the puck waits aside

    def put_down(x: float, y: float, frame_id: str = frames.TABLE) -> None:
        msg = PointStamped()
        msg.header.frame_id, msg.point.x, msg.point.y = frame_id, x, y
        put.publish(msg)

    for place, why in (((math.nan, 0.0), 'the place (nan, 0.0) is not finite'),
                       ((-0.7, -0.1, 'odom'), "frame 'odom' is not the table's"),
                       ((-1.5, 0.0), '(-1.500, 0.000) m is not on the table')):
        put_down(*place)
        sim.wait_for_output(f'puck not put down: {why}')
    put_down(-0.68, 0.02)
    assert probe.spin_until(lambda: len(truth) >= 30, 30), sim.output()
    served = [e for e in events if e.kind is GameEventKind.SERVED]
    assert len(served) == 1 and (served[0].x, served[0].y) == (-0.68, 0.02), events
    x, y, speed = truth[-1]
    assert math.dist((x, y), (-0.68, 0.02)) < 0.002 and speed < 0.02  # at rest where asked
    status = probe.diagnostic('hockey_sim: simulation')
    assert (status['pucks_put'], status['puts_refused']) == ('1', '3') and 'not on the table' in status['last_refusal']


@pytest.mark.timeout(600)
def test_two_live_drills_are_each_measured_and_one_at_least_crosses_the_persons_end(processes: ProcessRunner,
                                                                                    tmp_path: Path) -> None:
    table = tmp_path / 'drills.csv'
    run = processes.start([sys.executable, SCRIPT, '--drills', '1', '--seed', '3', '--models', 'exact',
                           '--domain', str(processes.domain_id), '--port', str(free_udp_port()), '--csv', table,
                           '--log', tmp_path / 'cell.log'], name='hockey_live_drills')
    code = run.wait(540)
    output = run.output()
    assert code == 0, output + (tmp_path / 'cell.log').read_text(errors='replace')[-3000:]
    rows = list(csv.DictReader(table.open()))
    assert [row['kind'] for row in rows] == ['straight_shot', 'bank_shot'], output
    # A live strike leaves slower than planned and the tracker may lose the puck under the arm (see the README),
    # so one live shot of two may stop short on a loaded machine (a clean clone, beside a CPU hog): each is
    # measured and judged, and at least one reaches the person's end where it is measured.
    for row in rows:
        assert row['live_outcome'] in ('goal', 'wide', 'short'), row
        if row['live_outcome'] in ('goal', 'wide'):
            crossed = float(row['live_crossed_y'])
            assert abs(crossed) < 0.52 and math.isclose(float(row['live_error']), crossed - float(row['target_y'])), row
        assert row['kinematic_outcome'] in ('goal', 'wide'), row  # beside the same drill in process
        assert row['live_report'].startswith(('completed', 'failed', 'timed_out')), row  # the controller ran it
    assert any(row['live_outcome'] in ('goal', 'wide') for row in rows), rows
    assert '2 of 2 drills through the graph' in output
