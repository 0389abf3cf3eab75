"""The arm driver's figures: inverse kinematics per paddle command, and its 500 Hz loop against the emulated controller.

    source scripts/env.sh && colcon build ... && python benchmarks/arm_driver.py

IK: :meth:`ArmKinematics.solve` as the driver calls it every controller period (seeded from the last
solution, one refining step at least) along paddle paths through the reachable workspace, and from
the rest posture to random reachable points (a cold solve: what a jump in the command costs); then
the whole of :meth:`ArmDriverCore.on_state` (reference, IK, limits, the braking least squares when
needed) in the 10,000-command fuzz of the tests. Loop: the real ``arm_driver`` process, enabled and
streamed paddle commands at 50 Hz, against the emulated joint controller sending STATE every 2 ms of
wall time on a UDP port of this machine: the answer's latency (STATE sent to SETPOINTS read) and the
period error of the answers (the interval between two read, less 2 ms), with the controller's own
sending jitter beside them (it is a Python thread here, the real one is a servo computer).
"""

from __future__ import annotations

import itertools
import statistics
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / 'test'))

from lfo_msgs_py import codecs, frames, topics
from lfo_msgs_py.ros.endpoints import publisher
from lfo_msgs_py.values import PaddlePoint, PaddleTrajectory
from lfo_primitives_ros.hockey.arm_protocol import ControllerState
from support.arm import ControllerThread, enabled_loop, fuzz, kinematics, reachability
from support.ros_graph import GraphProbe, ProcessRunner, executable

LOOP_SECONDS = 10.0


def _ms(values: list[float]) -> str:
    ordered = sorted(values)
    return f'median {statistics.median(ordered) * 1e3:.3f} ms, p99 {ordered[int(0.99 * (len(ordered) - 1))] * 1e3:.3f} ms'


def ik() -> None:
    k, reach = kinematics(), reachability()
    rng = np.random.default_rng(0)
    cells = reach.cells + reach.spacing / 2
    tracking, cold = [], []
    for _ in range(20):  # paths at 1.5 m/s (3 mm per 2 ms period) between random reachable points
        a, b = cells[rng.integers(len(cells))], cells[rng.integers(len(cells))]
        seed = k.solve(float(a[0]), float(a[1]), reach.seed(float(a[0]), float(a[1]))).q
        for s in np.linspace(0.0, 1.0, max(2, int(np.linalg.norm(b - a) / 0.003))):
            x, y = a + s * (b - a)
            start = time.perf_counter()
            result = k.solve(float(x), float(y), seed, restarts=0, posture_gain=0.0005, refine=True)
            tracking.append(time.perf_counter() - start)
            seed = result.q
    for point in cells[rng.integers(len(cells), size=500)]:
        start = time.perf_counter()
        k.solve(float(point[0]), float(point[1]), k.rest)
        cold.append(time.perf_counter() - start)
    print(f'IK per command, tracking (seeded, {len(tracking)} solves): {_ms(tracking)}')
    print(f'IK per command, cold from the rest posture ({len(cold)} solves): {_ms(cold)}')
    loop = enabled_loop()
    core, times = loop.core, []
    on_state = core.on_state

    def timed(state: ControllerState) -> bytes:
        start = time.perf_counter()
        reply = on_state(state)
        times.append(time.perf_counter() - start)
        return reply

    core.on_state = timed  # type: ignore[method-assign]
    fuzz(loop, 10_000, seed=12)
    print(f'driver core per STATE frame in the 10,000-command fuzz ({len(times)} frames, '
          f'{core.shaping_limited} braked): {_ms(times)}')


def jitter() -> None:
    with tempfile.TemporaryDirectory() as logs, ProcessRunner(log_dir=Path(logs)) as processes, \
            ControllerThread(realtime=True) as arm, GraphProbe(processes.domain_id) as probe:
        processes.start([executable('lfo_primitives_ros', 'arm_driver'), '--ros-args', '-p', f'address:={arm.address}'],
                        name='arm_driver')
        commands = publisher(probe.node, topics.HOCKEY_PADDLE_TRAJECTORY)
        if not probe.spin_until(lambda: commands.get_subscription_count() > 0 and len(arm.peer.received) > 100, 60):
            raise RuntimeError('arm_driver did not answer the controller')
        from std_srvs.srv import Trigger

        client = probe.node.create_client(Trigger, '/arm_driver/enable')
        client.wait_for_service(timeout_sec=20)
        future = client.call_async(Trigger.Request())
        probe.spin_until(future.done, 20)
        if not future.result().success:
            raise RuntimeError(future.result().message)
        first = len(arm.peer.received)
        rng = np.random.default_rng(1)
        end = time.monotonic() + LOOP_SECONDS
        while time.monotonic() < end:
            x, y = rng.uniform([-0.9, -0.4], [-0.6, 0.25])
            commands.publish(codecs.paddle_trajectory_to_msg(PaddleTrajectory(stamp_ns=0, frame_id=frames.TABLE, points=(
                PaddlePoint(time_s=0.2, x=float(x), y=float(y)),))))
            probe.spin_until(lambda: False, 0.02)
        received = arm.peer.received[first:]
    latency = [at - arm.sent_at[frame.answers] for at, frame in received if frame.answers in arm.sent_at]
    arrivals = [at for at, _ in received]
    period_error = [abs(b - a - 0.002) for a, b in itertools.pairwise(arrivals)]
    sent = sorted(arm.sent_at.values())
    send_error = [abs(b - a - 0.002) for a, b in itertools.pairwise(sent)]
    answered = len({frame.answers for _, frame in received})
    print(f'500 Hz loop, real arm_driver against the emulated controller, {LOOP_SECONDS:g} s enabled, commands at 50 Hz:')
    print(f'  {answered} STATE frames answered of {round(LOOP_SECONDS / 0.002)} sent')
    print(f'  answer latency (STATE sent -> SETPOINTS read): {_ms(latency)}')
    print(f'  period error of the answers |interval - 2 ms|: {_ms(period_error)}')
    print(f"  the emulated controller's own sending error |interval - 2 ms|: {_ms(send_error)}")


if __name__ == '__main__':
    ik()
    jitter()
