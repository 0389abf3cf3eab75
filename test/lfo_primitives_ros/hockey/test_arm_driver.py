"""The arm driver's safety, measured on the plant's ground truth: driver core, emulated controller and servos in one process.

Every figure is counted over simulated controller periods; nothing depends on wall time.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from lfo_primitives_ros.hockey.arm_driver import ArmDriverCore, Mode, PaddleTrajectory
from lfo_primitives_ros.hockey.table import PhysicsNoise, load_table
from lfo_sim_bridge.hockey.physics import HockeyPhysics
from support.arm import URDF, IdealServos, Loop, SimulatedArm, enabled_loop, fuzz, humanoid, kinematics
from support.ros_graph import REPO_ROOT

_FLOAT32 = 1e-5
_NONE = {'position': 0, 'velocity': 0, 'acceleration': 0, 'height': 0, 'tilt': 0, 'workspace': 0}


def _command(x: float, y: float, t: float = 0.1, vx: float = 0.0, vy: float = 0.0) -> PaddleTrajectory:
    return PaddleTrajectory(np.array([t]), np.array([[x, y]]), np.array([[vx, vy]]))


def _count(core: ArmDriverCore, times: np.ndarray, q: np.ndarray, qd: np.ndarray, heights: np.ndarray | None = None, *,
           position_rad: float = _FLOAT32, acceleration: float = 1e-3) -> dict[str, int]:
    """Joint position (95 % range + ``position_rad``), velocity, acceleration (limit x (1 + ``acceleration``)),
    paddle height (5 mm), tilt (2 degrees) and workspace (1 mm) violations of a joint trajectory; the paddle's
    pose from the joints (pinocchio) unless ``heights`` are measured."""
    k, limits = kinematics(), core.limits
    accel = np.diff(qd, axis=0) / np.diff(times)[:, None]
    arm = core.humanoid.index(k.limits.names)
    height = tilt = outside = 0
    x_range, y_range = core.workspace.x_range, core.workspace.y_range
    for i, joints in enumerate(q):
        rotation, position = k.paddle_pose(joints[arm])
        height += abs(position[2] if heights is None else heights[i]) > 5e-3
        tilt += math.degrees(math.acos(min(1.0, rotation[2, 2]))) > 2.0
        outside += not (x_range[0] - 1e-3 <= position[0] <= x_range[1] + 1e-3
                        and y_range[0] - 1e-3 <= position[1] <= y_range[1] + 1e-3)
    return {
        'position': int(np.sum((q < limits.lower - position_rad) | (q > limits.upper + position_rad))),
        'velocity': int(np.sum(np.abs(qd) > limits.velocity * (1 + _FLOAT32))),
        'acceleration': int(np.sum(np.abs(accel) > limits.acceleration * (1 + acceleration))),
        'height': int(height), 'tilt': int(tilt), 'workspace': int(outside),
    }


def _violations(loop: Loop) -> dict[str, int]:
    """The violations of what the controller gave the plant (the driver's set-points as received)."""
    applied = loop.applied
    return _count(loop.core, np.array([a[0] for a in applied]), np.array([a[1] for a in applied]),
                  np.array([a[2] for a in applied]))


def test_nothing_moves_until_enabled() -> None:
    loop = Loop()
    start = loop.plant.q.copy()
    loop.core.command(_command(-0.6, 0.1))
    loop.run(0.5)
    assert loop.core.mode is Mode.HOLD and not loop.controller.tracking
    assert np.array_equal(loop.plant.q, start)


def test_ten_thousand_fuzzed_commands_give_no_violation() -> None:
    loop = enabled_loop()
    fuzz(loop, 10_000, seed=12)
    assert _violations(loop) == _NONE
    assert loop.core.rejected_commands > 1000 and loop.core.clamped_targets > 1000
    assert loop.core.shaping_limited > 0  # the paddle's path did turn more sharply than the joints could follow


@pytest.fixture(scope='module')
def simulated_fuzz() -> tuple[Loop, SimulatedArm]:
    """A shorter fuzz through MuJoCo's PD servos: what the arm did, not what it was told (the simulator's ground truth)."""
    arm = SimulatedArm(HockeyPhysics(load_table(REPO_ROOT / 'config' / 'hockey' / 'table.yaml'), urdf=URDF,
                                     noise=PhysicsNoise()))
    loop = enabled_loop(arm)
    fuzz(loop, 1_000, seed=5)
    return loop, arm


_SERVO_LAG_RAD = 0.025
"""The servos' position tracking error reaches 15-22 mrad in that fuzz (the light wrist roll, pushed by the shoulder's
motion): allowed beyond the 95 % range, which leaves at least 0.04 rad to every joint's end stop."""
_SERVO_OVERSHOOT = 0.15
"""A critically damped PD servo fed position and velocity overshoots a velocity ramp by up to 13.5 %."""


def test_fuzzed_commands_give_no_violation_on_the_simulated_arm(simulated_fuzz: tuple[Loop, SimulatedArm]) -> None:
    loop, arm = simulated_fuzz
    samples = arm.samples
    times, q, qd = np.array([s[0] for s in samples]), np.array([s[1] for s in samples]), np.array([s[2] for s in samples])
    limits = loop.core.limits
    counted = _count(loop.core, times, q, qd, np.array([s[3] for s in samples]), position_rad=_SERVO_LAG_RAD)
    counted['velocity'] = int(np.sum(np.abs(qd) > limits.velocity * (1 + _SERVO_OVERSHOOT)))
    del counted['acceleration']  # the next test's
    assert counted == {key: 0 for key in counted}
    assert loop.core.rejected_commands > 100 and loop.core.clamped_targets > 100 and len(samples) > 1500


@pytest.mark.xfail(strict=True, reason="known gap of the simulated servos, not of the driver's set-points (whose "
                   "accelerations stay within the limits): HockeyPhysics' PD gains come from each joint's inertia at one "
                   "posture, so the shoulder's motion pushes the light wrist roll to 2-3x its acceleration limit (1.5-2x "
                   "over 20 ms) with 15 mrad of tracking error")
def test_the_simulated_arm_accelerates_within_the_limits(simulated_fuzz: tuple[Loop, SimulatedArm]) -> None:
    loop, arm = simulated_fuzz
    times, qd = np.array([s[0] for s in arm.samples]), np.array([s[2] for s in arm.samples])
    accel = np.diff(qd, axis=0) / np.diff(times)[:, None]
    assert int(np.sum(np.abs(accel) > loop.core.limits.acceleration * (1 + _SERVO_OVERSHOOT))) == 0


def test_no_command_for_100_ms_decelerates_to_a_stop_within_the_limits() -> None:
    loop = enabled_loop()
    for _ in range(10):  # streamed every 20 ms, as an agent does
        loop.core.command(PaddleTrajectory(np.array([0.5]), np.array([[-0.6, 0.25]]), np.array([[0.0, 0.0]])))
        loop.run(0.02)
    assert np.max(np.abs(loop.plant.qd)) > 0.3  # it was moving when the commands stopped
    loop.run(0.5)
    assert loop.core.timeouts == 1 and loop.core.stopped_for_timeout
    assert np.max(np.abs(loop.plant.qd)) < 1e-4
    assert _violations(loop) == {'position': 0, 'velocity': 0, 'acceleration': 0, 'height': 0, 'tilt': 0, 'workspace': 0}


def test_stop_decelerates_then_holds() -> None:
    loop = enabled_loop()
    loop.core.command(_command(-0.6, 0.2, t=0.4))
    loop.run(0.1)
    loop.core.stop()
    loop.run(0.5)
    assert loop.core.mode is Mode.HOLD and not loop.controller.tracking
    assert _violations(loop)['acceleration'] == 0


def test_bad_commands_are_rejected_and_counted() -> None:
    loop = enabled_loop()
    core = loop.core
    bad = [PaddleTrajectory(np.zeros(0), np.zeros((0, 2)), np.zeros((0, 2))),
           PaddleTrajectory(np.array([0.1]), np.array([[math.nan, 0.0]]), np.zeros((1, 2))),
           PaddleTrajectory(np.array([0.1]), np.array([[1e9, 0.0]]), np.zeros((1, 2))),
           PaddleTrajectory(np.array([0.2, 0.1]), np.zeros((2, 2)), np.zeros((2, 2))),
           PaddleTrajectory(np.array([0.1]), np.zeros((1, 2)), np.zeros((0, 2))),
           PaddleTrajectory(np.array([[0.1]]), np.zeros((1, 2)), np.zeros((1, 2)))]
    for trajectory in bad:
        assert core.command(trajectory) is not None
    assert core.rejected_commands == len(bad)
    assert core.command_head(math.inf, 0.0) is not None


def test_a_lost_link_holds_and_the_driver_waits_to_be_enabled_again() -> None:
    loop = enabled_loop()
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
    loop = enabled_loop()
    loop.core.command_head(5.0, -5.0)
    loop.core.command(_command(-0.7, -0.1))
    loop.run(1.0)
    head = loop.core.humanoid.index(['head_pan', 'head_tilt'])
    assert np.allclose(loop.plant.q[head], [loop.core.params.head_pan_limits[1], loop.core.params.head_tilt_limits[0]],
                       atol=1e-6)


def _posture(arm_q: np.ndarray) -> np.ndarray:
    q = np.zeros(len(humanoid().joint_names))
    q[humanoid().index(kinematics().limits.names)] = arm_q
    return q


def test_enabling_off_the_table_homes_in_joint_space_within_the_limits_then_follows() -> None:
    limits = kinematics().limits
    loop = Loop(IdealServos(_posture(limits.lower)))  # folded, the paddle 0.22 m above the table's end
    loop.run(0.02)
    assert loop.core.enable() is None and loop.core.mode is Mode.HOMING
    loop.core.command(_command(-0.6, 0.2))  # not followed while homing
    loop.run(1.5)
    assert loop.core.mode is Mode.AGENT
    arm = loop.core.humanoid.index(limits.names)
    assert np.allclose(loop.plant.q[arm], kinematics().rest, atol=1e-3)
    counted = _violations(loop)
    assert counted['velocity'] == counted['acceleration'] == 0
    paddle = []
    for _ in range(50):  # streamed every 20 ms, as an agent does (each one re-plans from where the paddle is going)
        loop.core.command(_command(-0.7, 0.05, t=0.3))
        loop.run(0.02)
        paddle.append(loop.core.paddle_state().position[:2])
    assert np.allclose(paddle[-1], [-0.7, 0.05], atol=1e-3)
    assert np.max(np.array(paddle)[:, 1]) < 0.05 + 1e-3  # and it did not overshoot the target


def test_stop_while_homing_decelerates_on_the_line_then_holds() -> None:
    loop = Loop(IdealServos(_posture(kinematics().limits.lower)))
    loop.run(0.02)
    assert loop.core.enable() is None
    loop.run(0.2)
    loop.core.stop()
    loop.run(0.5)
    assert loop.core.mode is Mode.HOLD and not loop.controller.tracking
    counted = _violations(loop)
    assert counted['velocity'] == counted['acceleration'] == 0


def test_enabling_is_refused_when_homing_would_take_the_paddle_through_the_table() -> None:
    loop = Loop(IdealServos(np.zeros(len(humanoid().joint_names))))  # hanging below the table's end
    loop.run(0.02)
    reason = loop.core.enable()
    assert reason is not None and 'into the table' in reason
    loop.run(0.2)
    assert loop.core.mode is Mode.HOLD and not loop.controller.tracking
