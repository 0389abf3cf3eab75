"""The hockey physics against the identified values: decay, rim and mallet restitution, no tunnelling, the arm's servos."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from lfo_primitives_ros.hockey.humanoid import Humanoid
from lfo_primitives_ros.hockey.table import PhysicsNoise, load_table
from lfo_sim_bridge.hockey.physics import PERSON_PADDLE, RIM, ROBOT_PADDLE, TIMESTEP_S, HockeyPhysics
from support.ros_graph import REPO_ROOT

TABLE = load_table(REPO_ROOT / 'config' / 'hockey' / 'table.yaml')
URDF = REPO_ROOT / 'config' / 'hockey' / 'humanoid.urdf'
QUIET = PhysicsNoise()
READY = np.array([0.0, 0.742, -0.193, 0.015, 0.586, -1.364, -0.094, -0.037, 0.422])
"""A pose with the paddle flat on the surface at (-0.75, 0), inside every joint's limits (least squares, pinocchio)."""


@pytest.fixture(scope='module')
def bare() -> HockeyPhysics:
    """Puck, rims and the person's mallet: what the puck's own values are measured on (a fast model)."""
    physics = HockeyPhysics(TABLE, urdf=None, noise=QUIET)
    physics.set_person_paddle_target(0.7, 0.2)
    physics.step(1.0)  # the mallet goes to the hand and rests there
    return physics


@pytest.fixture(scope='module')
def arm() -> HockeyPhysics:
    physics = HockeyPhysics(TABLE, urdf=URDF, noise=QUIET)
    physics.set_joint_positions(READY)
    return physics


def _first_contact(physics: HockeyPhysics, kind: str, limit_s: float = 3.0):
    physics.contacts_since_last()
    for _ in range(round(limit_s / 0.01)):
        physics.step(0.01)
        contacts = [c for c in physics.contacts_since_last() if c.kind == kind]
        if contacts:
            return contacts[0]
    raise AssertionError(f'no {kind} contact within {limit_s} s')


@pytest.mark.parametrize('speed', [0.5, 1.0, 2.0, 4.0])
def test_puck_speed_decays_at_the_identified_rate(bare: HockeyPhysics, speed: float) -> None:
    bare.place_puck(-0.8, 0.0, speed * 0.6, 0.0)  # moving along the table's length, touching nothing for 1 s
    start = math.hypot(bare.puck().vx, bare.puck().vy)
    bare.step(1.0)
    assert not bare.contacts_since_last()
    decay = -math.log(math.hypot(bare.puck().vx, bare.puck().vy) / start)
    assert 0.2 <= decay <= 0.35
    assert decay == pytest.approx(TABLE.puck_decay_per_s, rel=0.02)


@pytest.mark.parametrize('angle_deg', [10, 30, 45, 60, 80])
@pytest.mark.parametrize('speed', [0.5, 2.0, 4.0])
def test_rim_restitution_and_tangential_retention_at_every_angle_and_speed(bare: HockeyPhysics, angle_deg: float,
                                                                           speed: float) -> None:
    angle = math.radians(angle_deg)  # from the rim's face
    bare.place_puck(-0.5, 0.42, speed * math.cos(angle), speed * math.sin(angle))
    contact = _first_contact(bare, RIM)
    normal = np.array(contact.normal)
    assert normal == pytest.approx([0.0, -1.0], abs=1e-6)  # the left rim, pushing towards -y
    v_in, v_out = np.array(contact.velocity_in), np.array(contact.velocity_out)
    assert -(v_out @ normal) / (v_in @ normal) == pytest.approx(0.8, abs=0.02)
    tangent = np.array([1.0, 0.0])
    assert (v_out @ tangent) / (v_in @ tangent) == pytest.approx(0.84, abs=0.02)
    assert bare.puck().vy < 0  # going back into the table


@pytest.mark.parametrize('kind', [PERSON_PADDLE, ROBOT_PADDLE])
@pytest.mark.parametrize('speed', [0.5, 2.0, 4.0])
def test_mallet_restitution(bare: HockeyPhysics, arm: HockeyPhysics, kind: str, speed: float) -> None:
    physics = bare if kind == PERSON_PADDLE else arm
    mallet = physics.person_paddle() if kind == PERSON_PADDLE else physics.robot_paddle()
    towards = 1.0 if kind == ROBOT_PADDLE else -1.0  # the side the puck comes from
    physics.place_puck(mallet.x + 0.3 * towards, mallet.y + 0.05, -speed * towards, -speed / 6)  # an off-centre hit
    contact = _first_contact(physics, kind)
    normal = np.array(contact.normal)
    relative_in = np.array(contact.velocity_in) - contact.other_velocity
    relative_out = np.array(contact.velocity_out) - contact.other_velocity_out  # the held mallet recoils a little
    assert -(relative_out @ normal) / (relative_in @ normal) == pytest.approx(0.8, abs=0.05)
    assert physics.puck().vx * towards > 0  # sent back


def test_no_tunnelling_at_10_m_s() -> None:
    physics = HockeyPhysics(TABLE, urdf=None, noise=QUIET, seed=3)
    rng = np.random.default_rng(1)
    half_length, half_width = TABLE.length / 2, TABLE.width / 2
    impacts = 0
    for _ in range(20):
        heading = rng.uniform(0, 2 * math.pi)
        physics.place_puck(rng.uniform(-0.5, 0.5), rng.uniform(-0.3, 0.3), 10 * math.cos(heading), 10 * math.sin(heading))
        for _ in range(300):
            physics.step(TIMESTEP_S)
            puck = physics.puck()
            if abs(puck.x) > half_length:  # through a goal: off the table, and no rim to hit any more
                assert abs(puck.y) < TABLE.goal_width / 2
                break
            assert abs(puck.y) < half_width  # the centre never crosses a side rim's face
        impacts += sum(c.kind == RIM for c in physics.contacts_since_last())
    assert impacts >= 20


def test_a_shot_runs_the_analytic_straight_line_without_friction() -> None:
    frictionless = dataclasses.replace(TABLE, puck_decay_per_s=0.0)
    physics = HockeyPhysics(frictionless, urdf=None, noise=QUIET)
    x0, y0, vx, vy = -0.7, -0.3, 1.5, 0.5
    physics.place_puck(x0, y0, vx, vy)
    for k in range(1, 41):
        physics.step(0.01)
        t = k * 0.01
        assert (physics.puck().x, physics.puck().y) == pytest.approx((x0 + vx * t, y0 + vy * t), abs=1e-6)
    damped = HockeyPhysics(TABLE, urdf=None, noise=QUIET)
    damped.place_puck(x0, y0, vx, vy)
    damped.step(0.4)
    travel = (1 - math.exp(-TABLE.puck_decay_per_s * 0.4)) / TABLE.puck_decay_per_s
    assert (damped.puck().x, damped.puck().y) == pytest.approx((x0 + vx * travel, y0 + vy * travel), abs=1e-4)


def test_noise_is_seeded_and_changes_impacts() -> None:
    noise = PhysicsNoise(restitution_sd=0.05, angle_sd_rad=0.05, acceleration_sd=0.1, period_s=0.02)

    def run(seed: int) -> tuple[float, float]:
        physics = HockeyPhysics(TABLE, urdf=None, noise=noise, seed=seed)
        physics.place_puck(-0.5, 0.3, 1.0, 2.0)
        physics.step(1.0)
        return physics.puck().x, physics.puck().y

    assert run(5) == run(5)
    assert run(5) != run(6)


def test_the_paddle_keeps_its_place_in_the_fused_model(arm: HockeyPhysics) -> None:
    humanoid = Humanoid(URDF)
    rng = np.random.default_rng(2)
    limits = humanoid.limits(humanoid.joint_names).shrunk(0.9)
    for _ in range(5):
        q = rng.uniform(limits.lower, limits.upper)
        arm.set_joint_positions(q)
        _, expected = humanoid.frame_poses(q, ['paddle'])['paddle']
        paddle = arm.robot_paddle()
        assert (paddle.x, paddle.y, paddle.z) == pytest.approx(tuple(expected), abs=1e-6)
    arm.set_joint_positions(READY)
    assert (arm.robot_paddle().x, arm.robot_paddle().y, arm.robot_paddle().z) == pytest.approx((-0.75, 0.0, 0.0), abs=1e-3)


def test_the_arm_follows_joint_targets_within_its_limits(arm: HockeyPhysics) -> None:
    arm.set_joint_positions(READY)
    arm.place_puck(0.5, 0.3, 0.0, 0.0)
    humanoid = Humanoid(URDF)
    limits = humanoid.limits(humanoid.joint_names)
    amplitude = np.full(len(READY), 0.15)
    errors = []
    for k in range(1000):  # a 1 Hz swing of every joint, set-points at 500 Hz as the joint controller sends them
        t = (k + 1) * 0.002
        phase = 2 * math.pi * t
        arm.set_joint_targets(READY + amplitude * np.sin(phase), amplitude * 2 * math.pi * np.cos(phase))
        arm.step(0.002)
        q, _ = arm.joint_state()
        assert np.all(q >= limits.lower - 1e-3) and np.all(q <= limits.upper + 1e-3)
        if t > 0.5:
            errors.append(np.abs(q - (READY + amplitude * np.sin(phase))).max())
    assert max(errors) < 0.01  # rad: 1 cm at the paddle's reach


def test_bad_commands_are_refused(arm: HockeyPhysics) -> None:
    with pytest.raises(ValueError, match='expected 9 values'):
        arm.set_joint_targets(np.zeros(7), np.zeros(7))
    with pytest.raises(ValueError, match='not finite'):
        arm.set_joint_targets(np.full(9, np.nan), np.zeros(9))
    with pytest.raises(ValueError, match='whole number'):
        arm.step(0.0015)
