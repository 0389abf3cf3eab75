"""The arm's IK: every point of the reachable workspace is reached within 1 mm with the paddle flat, inside 95 % limits."""

from __future__ import annotations

import math

import numpy as np

from support.arm import kinematics, reachability


def test_ik_reaches_every_point_of_the_reachable_workspace_flat() -> None:
    k, reach = kinematics(), reachability()
    rng = np.random.default_rng(3)
    cells = reach.cells[rng.integers(0, len(reach.cells), 300)]
    points = cells + rng.uniform(0, reach.spacing, cells.shape)
    points = np.vstack((points, reach.cells, reach.cells + reach.spacing * 0.999))
    misses = []
    for x, y in points:
        if not reach.contains(float(x), float(y)):
            continue
        result = k.solve(float(x), float(y), reach.seed(float(x), float(y)))
        rotation, position = k.paddle_pose(result.q)
        tilt = math.degrees(math.acos(min(1.0, rotation[2, 2])))
        inside = np.all(result.q >= k.limits.lower - 1e-12) and np.all(result.q <= k.limits.upper + 1e-12)
        if not (np.hypot(position[0] - x, position[1] - y) <= 1e-3 and abs(position[2]) <= 5e-3 and tilt <= 2.0 and inside):
            misses.append((x, y))
    assert misses == []


def test_the_workspace_is_a_part_of_the_robots_half() -> None:
    x_min, x_max, y_min, y_max = reachability().bounds()
    assert -0.974 < x_min < x_max < 0 and -0.519 < y_min < y_max < 0.519
    assert 0.2 < x_max - x_min and 0.5 < y_max - y_min


def test_an_unreachable_target_is_clamped_to_the_nearest_reachable_point() -> None:
    reach = reachability()
    for target in ((-0.1, 0.0), (-0.9, 0.45), (5.0, -5.0)):
        x, y, moved = reach.clamp(*target)
        assert moved and reach.contains(x, y) and kinematics().solve(x, y, reach.seed(x, y)).reached
    assert reach.clamp(-0.7, -0.1) == (-0.7, -0.1, False)


def test_forward_kinematics_velocity_is_the_jacobians() -> None:
    k = kinematics()
    q, qd = k.rest, np.linspace(-0.5, 0.5, 7)
    state = k.paddle_state(q, qd)
    _, later = k.paddle_pose(q + qd * 1e-6)
    assert np.allclose((later - state.position) / 1e-6, state.linear_velocity, atol=1e-4)
    assert state.tilt_rad < math.radians(0.5)
