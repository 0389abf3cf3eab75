"""``arm_driver`` as a process against the emulated joint controller over UDP: hold, fuzz, timeout, stop, link loss.

The controller runs in the test process on a thread of its own (lockstep: every 2 ms of its clock it
waits for the driver's answer), so the figures are counted on the set-points the controller actually
received, whatever the machine's load; nothing is timed.
"""

from __future__ import annotations

import math
import time

import numpy as np
import pytest
from geometry_msgs.msg import Transform, Twist
from std_srvs.srv import Trigger
from trajectory_msgs.msg import MultiDOFJointTrajectory, MultiDOFJointTrajectoryPoint

from lfo_msgs_py import codecs, frames, topics
from lfo_msgs_py.ros.endpoints import publisher, subscription
from lfo_msgs_py.values import PaddlePoint, PaddleTrajectory
from lfo_primitives_ros.hockey.arm_protocol import JointSetpoints
from support.arm import ControllerThread, humanoid
from support.ros_graph import GraphProbe, ProcessRunner, executable

pytestmark = pytest.mark.integration

_FLOAT32 = 1e-5


def _violations(frames_received: list[JointSetpoints]) -> dict[str, int]:
    """Position (95 %), velocity and acceleration violations of the enabled set-points, in the order answered."""
    enabled = sorted((f for f in frames_received if f.enable), key=lambda f: f.answers)
    limits = humanoid().limits(humanoid().joint_names).shrunk(0.95)
    times = np.array([f.answers for f in enabled]) / 1e6
    q, qd = np.array([f.position for f in enabled]), np.array([f.velocity for f in enabled])
    steps = np.diff(times)
    consecutive = np.abs(steps - 0.002) < 1e-6  # an answer lost on the way leaves no acceleration to measure
    accel = (np.diff(qd, axis=0) / np.maximum(steps, 1e-9)[:, None])[consecutive]
    return {'position': int(np.sum((q < limits.lower - _FLOAT32) | (q > limits.upper + _FLOAT32))),
            'velocity': int(np.sum(np.abs(qd) > limits.velocity * (1 + _FLOAT32))),
            'acceleration': int(np.sum(np.abs(accel) > limits.acceleration * (1 + 1e-3)))}


def _command(points: list[tuple[float, float, float, float, float]]) -> MultiDOFJointTrajectory:
    return codecs.paddle_trajectory_to_msg(PaddleTrajectory(stamp_ns=0, frame_id=frames.TABLE, points=tuple(
        PaddlePoint(time_s=t, x=x, y=y, vx=vx, vy=vy) for t, x, y, vx, vy in points)))


def _malformed(kind: int) -> MultiDOFJointTrajectory:
    msg = _command([(0.1, -0.7, 0.0, 0.0, 0.0)])
    if kind == 0:
        msg.joint_names = ['elbow']
    elif kind == 1:
        msg.header.frame_id = 'camera'
    elif kind == 2:
        msg.points[0].transforms = []
    elif kind == 3:
        msg.points[0].transforms[0].translation.x = math.nan
    elif kind == 4:
        msg.points = []
    else:
        msg.points.append(MultiDOFJointTrajectoryPoint(transforms=[Transform(), Transform()], velocities=[Twist()]))
    return msg


def _wait(probe: GraphProbe, done, timeout: float = 30.0) -> None:
    assert probe.spin_until(done, timeout), 'not within the timeout (a stalled process, not a slow one)'


def _periods(received: list, n: int) -> None:
    """Until the controller has read ``n`` more set-points (the driver's answers: its loop ran n more times)."""
    target, deadline = len(received) + n, time.monotonic() + 30.0
    while len(received) < target:
        assert time.monotonic() < deadline, 'the driver stopped answering'
        time.sleep(0.0005)


def _call(probe: GraphProbe, service: str) -> Trigger.Response:
    client = probe.node.create_client(Trigger, service)
    assert client.wait_for_service(timeout_sec=20)
    future = client.call_async(Trigger.Request())
    _wait(probe, future.done)
    return future.result()


def test_the_arm_driver_holds_until_enabled_keeps_the_limits_under_fuzz_stops_and_survives_a_lost_link(
        processes: ProcessRunner, probe: GraphProbe) -> None:
    with ControllerThread() as arm:
        controller, received = arm.controller, arm.peer.received
        # A generous link timeout: on a loaded machine this process may not run for a while; the link loss below is real.
        processes.start([executable('lfo_primitives_ros', 'arm_driver'), '--ros-args', '-p', f'address:={arm.address}',
                         '-p', 'link_timeout_s:=1.0', '-p', 'reconnect_period_s:=0.2'], name='arm_driver')
        commands = publisher(probe.node, topics.HOCKEY_PADDLE_TRAJECTORY)
        _wait(probe, lambda: commands.get_subscription_count() > 0 and len(received) > 50)

        # Hold: commands before ~/enable move nothing.
        for _ in range(20):
            commands.publish(_command([(0.1, -0.6, 0.1, 0.0, 0.0)]))
            probe.spin_until(lambda: False, 0.005)
        _periods(received, 100)
        assert not any(f.enable for _, f in received) and controller.setpoints_applied == 0
        assert probe.diagnostic('arm_driver: arm')['mode'] == 'hold'

        response = _call(probe, '/arm_driver/enable')
        assert response.success, response.message
        _wait(probe, lambda: controller.tracking)

        # Fuzz: random, out of reach, huge, malformed, some in bursts (two per controller period).
        rng = np.random.default_rng(3)
        for _ in range(600):
            kind = int(rng.integers(0, 5))
            if kind == 0:
                msg = _malformed(int(rng.integers(0, 6)))
            else:
                n = int(rng.integers(1, 4))
                times = np.cumsum(rng.uniform(0.005, 0.15, n))
                xy = rng.uniform([-1.2, -0.7], [0.3, 0.7], (n, 2)) * (1e6 if kind == 1 else 1.0)
                v = rng.uniform(-4, 4, (n, 2))
                msg = _command([(t, x, y, vx, vy) for t, (x, y), (vx, vy) in zip(times, xy, v, strict=True)])
            commands.publish(msg)
            if kind == 4:
                commands.publish(msg)  # a burst: the next one before the controller's next period
            _periods(received, 1)  # at least one controller period between commands
        arm_status = probe.diagnostic('arm_driver: arm')
        assert int(arm_status['rejected_commands']) > 50 and int(arm_status['clamped_targets']) > 50, arm_status
        assert _violations([f for _, f in received]) == {'position': 0, 'velocity': 0, 'acceleration': 0}

        # No command for 100 ms (of the controller's clock): the arm decelerates to a stop within its limits.
        _periods(received, 200)
        assert max(abs(v) for v in received[-1][1].velocity) < 1e-4
        arm_status = probe.diagnostic('arm_driver: arm')
        assert 'no command' in arm_status['message'] and int(arm_status['timeouts']) >= 1, arm_status

        # ~/stop: the driver clears enable and the controller holds.
        commands.publish(_command([(0.3, -0.65, 0.05, 0.0, 0.0)]))
        response = _call(probe, '/arm_driver/stop')
        assert response.success
        _wait(probe, lambda: not controller.tracking)
        assert probe.diagnostic('arm_driver: arm')['mode'] == 'hold'
        assert _violations([f for _, f in received]) == {'position': 0, 'velocity': 0, 'acceleration': 0}

        # The link lost (the network drops): an error on /diagnostics; back: reconnected, holding until enabled.
        assert _call(probe, '/arm_driver/enable').success
        _wait(probe, lambda: controller.tracking)
        arm.peer.unplug()
        deadline = time.monotonic() + 30
        while (link := probe.diagnostic('arm_driver: link'))['level'] != b'\x02':
            assert time.monotonic() < deadline, link
        assert 'down' in link['message'] and not controller.tracking  # its own watchdog held the arm
        arm.peer.plug()
        deadline = time.monotonic() + 30
        while (link := probe.diagnostic('arm_driver: link'))['level'] != b'\x00':
            assert time.monotonic() < deadline, link
        assert probe.diagnostic('arm_driver: arm')['mode'] == 'hold'
        response = _call(probe, '/arm_driver/enable')
        assert response.success, response.message
        _wait(probe, lambda: controller.tracking)
        assert _violations([f for _, f in received]) == {'position': 0, 'velocity': 0, 'acceleration': 0}


def test_the_arm_driver_publishes_its_states_at_the_rate_asked_of_the_controllers_clock(
        processes: ProcessRunner, probe: GraphProbe) -> None:
    """Not at the controller's 500 Hz: what subscribes (players, bags) needs 100 Hz at most (here 50 Hz asked)."""
    joints: list[object] = []
    paddles: list[object] = []
    subscription(probe.node, topics.HOCKEY_JOINT_STATES, joints.append)
    subscription(probe.node, topics.HOCKEY_PADDLE_STATE, paddles.append)
    with ControllerThread() as arm:
        processes.start([executable('lfo_primitives_ros', 'arm_driver'), '--ros-args', '-p', f'address:={arm.address}',
                         '-p', 'link_timeout_s:=1.0', '-p', 'state_rate_hz:=50.0'], name='arm_driver')
        _wait(probe, lambda: len(joints) > 5 and len(paddles) > 5)
        start_s, start_joints, start_paddles = arm.now_s, len(joints), len(paddles)
        _wait(probe, lambda: arm.now_s >= start_s + 2.0, timeout=120.0)
        seconds = arm.now_s - start_s
    assert len(joints) - start_joints == pytest.approx(50 * seconds, rel=0.1)
    assert len(paddles) - start_paddles == pytest.approx(50 * seconds, rel=0.1)
