"""The arm driver's safety, measured on the plant's ground truth: driver core, emulated controller and servos in one process.

Every figure is counted over simulated controller periods; nothing depends on wall time.
"""

from __future__ import annotations

import math

import numpy as np

from lfo_primitives_ros.hockey.arm_driver import Mode, PaddleTrajectory
from support.arm import Loop, kinematics

_FLOAT32 = 1e-5


def _command(x: float, y: float, t: float = 0.1, vx: float = 0.0, vy: float = 0.0) -> PaddleTrajectory:
    return PaddleTrajectory(np.array([t]), np.array([[x, y]]), np.array([[vx, vy]]))


def _violations(loop: Loop) -> dict[str, int]:
    """Joint position, velocity, acceleration, paddle height, tilt and workspace violations on what the plant was given."""
    core, k = loop.core, kinematics()
    limits = core.limits
    times = np.array([a[0] for a in loop.applied])
    q = np.array([a[1] for a in loop.applied])
    qd = np.array([a[2] for a in loop.applied])
    accel = np.diff(qd, axis=0) / np.diff(times)[:, None]
    arm = core.humanoid.index(k.limits.names)
    height = tilt = outside = 0
    x_range, y_range = core.workspace.x_range, core.workspace.y_range
    for joints in q:
        rotation, position = k.paddle_pose(joints[arm])
        height += abs(position[2]) > 5e-3
        tilt += math.degrees(math.acos(min(1.0, rotation[2, 2]))) > 2.0
        outside += not (x_range[0] - 1e-3 <= position[0] <= x_range[1] + 1e-3
                        and y_range[0] - 1e-3 <= position[1] <= y_range[1] + 1e-3)
    return {
        'position': int(np.sum((q < limits.lower - _FLOAT32) | (q > limits.upper + _FLOAT32))),
        'velocity': int(np.sum(np.abs(qd) > limits.velocity * (1 + _FLOAT32))),
        'acceleration': int(np.sum(np.abs(accel) > limits.acceleration * (1 + 1e-3))),
        'height': int(height), 'tilt': int(tilt), 'workspace': int(outside),
    }


def _enabled_loop() -> Loop:
    loop = Loop()
    loop.run(0.02)
    assert loop.core.enable() is None
    return loop


def test_nothing_moves_until_enabled() -> None:
    loop = Loop()
    start = loop.plant.q.copy()
    loop.core.command(_command(-0.6, 0.1))
    loop.run(0.5)
    assert loop.core.mode is Mode.HOLD and not loop.controller.tracking
    assert np.array_equal(loop.plant.q, start)


def test_ten_thousand_fuzzed_commands_give_no_violation() -> None:
    loop = _enabled_loop()
    rng = np.random.default_rng(12)
    sent = 0
    while sent < 10_000:
        kind = rng.integers(0, 6)
        n = int(rng.integers(1, 5))
        times = np.cumsum(rng.uniform(0.005, 0.15, n))
        positions = rng.uniform([-1.2, -0.7], [0.3, 0.7], (n, 2))
        velocities = rng.uniform(-4, 4, (n, 2))
        if kind == 1:
            positions[rng.integers(0, n)] = [math.nan, 0.0]
        elif kind == 2:
            positions *= 1e6
        elif kind == 3:
            velocities = velocities[:-1] if n > 1 else np.zeros((0, 2))
        elif kind == 4:
            positions = rng.uniform([-0.92, -0.46], [-0.52, 0.33], (n, 2))
        loop.core.command(PaddleTrajectory(times, positions, velocities))
        sent += 1
        if kind == 5:  # a burst at 1 kHz: two commands each controller period
            loop.core.command(PaddleTrajectory(times, positions, velocities))
            sent += 1
            loop.tick()
        else:
            loop.run(0.002 * int(rng.integers(1, 4)))
    loop.run(0.3)
    assert _violations(loop) == {'position': 0, 'velocity': 0, 'acceleration': 0, 'height': 0, 'tilt': 0, 'workspace': 0}
    assert loop.core.rejected_commands > 1000 and loop.core.clamped_targets > 1000


def test_no_command_for_100_ms_decelerates_to_a_stop_within_the_limits() -> None:
    loop = _enabled_loop()
    for _ in range(10):  # streamed every 20 ms, as an agent does
        loop.core.command(PaddleTrajectory(np.array([0.5]), np.array([[-0.6, 0.25]]), np.array([[0.0, 0.0]])))
        loop.run(0.02)
    assert np.max(np.abs(loop.plant.qd)) > 0.3  # it was moving when the commands stopped
    loop.run(0.5)
    assert loop.core.timeouts == 1 and loop.core.stopped_for_timeout
    assert np.max(np.abs(loop.plant.qd)) < 1e-4
    assert _violations(loop) == {'position': 0, 'velocity': 0, 'acceleration': 0, 'height': 0, 'tilt': 0, 'workspace': 0}


def test_stop_decelerates_then_holds() -> None:
    loop = _enabled_loop()
    loop.core.command(_command(-0.6, 0.2, t=0.4))
    loop.run(0.1)
    loop.core.stop()
    loop.run(0.5)
    assert loop.core.mode is Mode.HOLD and not loop.controller.tracking
    assert _violations(loop)['acceleration'] == 0


def test_bad_commands_are_rejected_and_counted() -> None:
    loop = _enabled_loop()
    core = loop.core
    bad = [PaddleTrajectory(np.zeros(0), np.zeros((0, 2)), np.zeros((0, 2))),
           PaddleTrajectory(np.array([0.1]), np.array([[math.nan, 0.0]]), np.zeros((1, 2))),
           PaddleTrajectory(np.array([0.1]), np.array([[1e9, 0.0]]), np.zeros((1, 2))),
           PaddleTrajectory(np.array([0.2, 0.1]), np.zeros((2, 2)), np.zeros((2, 2))),
           PaddleTrajectory(np.array([0.1]), np.zeros((1, 2)), np.zeros((0, 2)))]
    for trajectory in bad:
        assert core.command(trajectory) is not None
    assert core.rejected_commands == len(bad)
    assert core.command_head(math.inf, 0.0) is not None


def test_a_lost_link_holds_and_the_driver_waits_to_be_enabled_again() -> None:
    loop = _enabled_loop()
    loop.core.command(_command(-0.6, 0.2, t=0.4))
    loop.run(0.1)
    loop.peer.unplug()
    loop.run(0.1)
    assert not loop.controller.tracking and loop.controller.watchdog_tripped  # the controller's own watchdog held it
    loop.core.link_lost()  # what the link supervisor reports
    loop.peer.plug()
    loop.run(0.1)
    assert loop.core.link_up and loop.core.mode is Mode.HOLD and not loop.controller.tracking
    assert loop.core.enable() is None
    loop.run(0.1)
    assert loop.controller.tracking


def test_head_set_points_stay_inside_the_head_limits() -> None:
    loop = _enabled_loop()
    loop.core.command_head(5.0, -5.0)
    loop.core.command(_command(-0.7, -0.1))
    loop.run(1.0)
    head = loop.core.humanoid.index(['head_pan', 'head_tilt'])
    assert np.allclose(loop.plant.q[head], [loop.core.params.head_pan_limits[1], loop.core.params.head_tilt_limits[0]],
                       atol=1e-6)
