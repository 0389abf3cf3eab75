"""The air hockey table's physics on MuJoCo: the puck, the rims and goals, both mallets and the humanoid's arm.

The model is built with ``mujoco.MjSpec`` from the humanoid's URDF (``config/hockey/humanoid.urdf``, the file
the arm driver's kinematics read, so the two cannot drift apart) plus the table file:

- The URDF's root link ``table`` is the table frame, fixed to the world; every moving joint of the humanoid
  gets a PD servo (a position and a velocity actuator whose forces add up, clamped at the URDF's effort by
  the joint's ``actuatorfrcrange``), as the humanoid's servo computer drives its joints. The servo
  computer compensates gravity (``gravcomp``, routed through the actuators so the effort limit holds).
- MuJoCo's URDF import fuses links joined by fixed joints into their parent (``fusestatic``); that would
  put the ``paddle`` link's geometry on ``r_hand`` and lose the ``paddle`` frame. The import here turns
  ``fusestatic`` off, so ``paddle`` stays a body of its own at the URDF's place (tested against
  pinocchio's frame pose). Its collision cylinder, ``robot_paddle``, touches the puck and the rims only;
  no other link of the humanoid collides with anything (the arm is above the puck when it plays).
- The puck slides in the surface's plane (slide x, slide y, hinge z for its spin), so it cannot leave the
  plane; the air cushion's drag is the slide joints' damping (``decay_per_s`` times the mass: exactly
  exponential speed decay). The person's mallet slides in the plane too, pulled to the person's hand by a
  stiff PD actuator. The surface itself touches nothing (nothing rests on it), the rims (end rims open at
  the goals) touch the puck and both mallets.

Impacts. The puck's contacts with the rims and mallets are explicit, frictionless contact pairs whose
``solref`` is negative (direct stiffness and damping of the contact's acceleration, so the bounce does not
depend on the masses) with constant impedance (``solimp`` 0.99 everywhere): a linear damped spring, whose
restitution is the same at every speed and angle. Stiffness and damping are tuned so that at 1 ms steps
the normal restitution is the table's (``_contact_solref``). A frictionless contact keeps the tangential
velocity; a rim's tangential retention (0.84, the same at every angle, which Coulomb friction is not) is
applied when the contact ends: the tangential velocity is scaled, and the impulse that removes spins the
puck. Then the impact's noise (restitution and direction jitter) is applied. Every impact ends as a
:class:`Contact` (time, where, velocities in and out) that :meth:`HockeyPhysics.contacts_since_last` hands on.

Speed. Python per 1 ms step would cost more than MuJoCo's step itself, so :meth:`HockeyPhysics.step` lets
MuJoCo run many steps in one call while the puck cannot reach a rim or a mallet within them (a bound
from their distances and speeds), and steps one at a time, watching contacts, only near one.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np

from lfo_primitives_ros.hockey.humanoid import Humanoid
from lfo_sim_bridge.hockey.table import PhysicsNoise, Table

__all__ = ['Contact', 'HockeyPhysics', 'PaddleState', 'PhysicsNoise', 'PuckState']

TIMESTEP_S = 0.001
RIM = 'rim'
ROBOT_PADDLE = 'robot_paddle'
PERSON_PADDLE = 'person_paddle'

_NO_COLLISION = 0
_RIM_BIT = 2
"""Rims have contype 2; both mallets have conaffinity 2: mallets collide with rims. The puck's contacts are explicit pairs."""
_MAX_BULK_STEPS = 20
_CLEARANCE_M = 0.003
_MALLET_SPEED_MARGIN = 2.0
"""m/s a mallet may gain during one bulk stretch (at most 20 ms: 100 m/s^2) beyond the speed it had."""


@dataclass(frozen=True, slots=True)
class PuckState:
    x: float
    y: float
    vx: float
    vy: float
    spin: float
    """rad/s about z."""


@dataclass(frozen=True, slots=True)
class PaddleState:
    """A mallet's bottom-face centre (m, table frame) and its planar velocity (m/s)."""

    x: float
    y: float
    z: float
    vx: float
    vy: float


@dataclass(frozen=True, slots=True, kw_only=True)
class Contact:
    """One impact of the puck, as the simulator knows it (ground truth for tests and labels).

    ``kind`` is ``rim``, ``robot_paddle`` or ``person_paddle``. ``time_s`` and ``x``, ``y`` are where the
    puck was when the contact began; ``normal`` points from the obstacle into the puck (at the contact's
    end). ``other_velocity`` is the mallet's velocity when the contact began (zero for a rim).
    """

    kind: str
    time_s: float
    x: float
    y: float
    normal: tuple[float, float]
    velocity_in: tuple[float, float]
    velocity_out: tuple[float, float]
    other_velocity: tuple[float, float] = (0.0, 0.0)


@dataclass(slots=True)
class _Touch:
    kind: str
    time_s: float
    x: float
    y: float
    velocity_in: np.ndarray
    other_velocity: np.ndarray
    normal: np.ndarray


def _contact_solref(restitution: float) -> tuple[float, float]:
    """Negative solref (stiffness, damping of the contact acceleration) whose bounce at 1 ms steps has ``restitution``.

    The contact is a damped spring of natural frequency ``omega`` (2.5 ms half period: stiff enough that a
    10 m/s puck goes at most ~8 mm into a rim, soft enough to take 2-3 steps); its damping ratio follows from
    the continuous spring's restitution ``exp(-pi zeta / sqrt(1 - zeta^2))``, corrected for what the
    discrete steps add (found with test/lfo_sim_bridge/hockey/test_physics.py's measurements).
    """
    omega = 1200.0
    log_e = math.log(max(restitution, 1e-3))
    zeta = -log_e / math.sqrt(math.pi**2 + log_e**2)
    return (-(omega**2), -2 * zeta * omega)


class HockeyPhysics:
    """The cell's physics, stepped in whole milliseconds, in the table frame and SI units."""

    def __init__(self, table: Table, *, urdf: str | Path, noise: PhysicsNoise | None = None, seed: int = 0,
                 servo_bandwidth_rad_s: float = 60.0, person_bandwidth_rad_s: float = 60.0) -> None:
        self.table = table
        self.noise = table.noise if noise is None else noise
        self._rng = np.random.default_rng(seed)
        self.humanoid = Humanoid(urdf)
        self.joint_names = self.humanoid.joint_names
        spec = self._spec(Path(urdf), servo_bandwidth_rad_s, person_bandwidth_rad_s)
        self.model = spec.compile()
        self.data = mujoco.MjData(self.model)
        m = self.model
        self._servo_gains(servo_bandwidth_rad_s)
        joint_ids = [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, name) for name in self.joint_names]
        self._arm_q = np.array([m.jnt_qposadr[j] for j in joint_ids])
        self._arm_v = np.array([m.jnt_dofadr[j] for j in joint_ids])
        actuator = mujoco.mjtObj.mjOBJ_ACTUATOR
        self._arm_pos_act = np.array([mujoco.mj_name2id(m, actuator, f'{n}_position') for n in self.joint_names])
        self._arm_vel_act = np.array([mujoco.mj_name2id(m, actuator, f'{n}_velocity') for n in self.joint_names])
        self._puck_q = m.jnt_qposadr[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, 'puck_x')]
        self._puck_v = m.jnt_dofadr[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, 'puck_x')]
        self._person_q = m.jnt_qposadr[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, 'person_x')]
        self._person_v = m.jnt_dofadr[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, 'person_x')]
        self._person_act = np.array([mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_ACTUATOR, name)
                                     for name in ('person_x_position', 'person_y_position', 'person_x_velocity',
                                                  'person_y_velocity')])
        self._paddle_body = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, 'paddle')
        self._puck_geom = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, 'puck')
        self._kind_of_geom = {mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, name): kind for name, kind in
                              [(ROBOT_PADDLE, ROBOT_PADDLE), (PERSON_PADDLE, PERSON_PADDLE)]}
        for g in range(m.ngeom):
            name = mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_GEOM, g) or ''
            if name.startswith('rim_'):
                self._kind_of_geom[g] = RIM
        self._touching: dict[int, _Touch] = {}
        self._contacts: list[Contact] = []
        self._velocity = np.zeros(6)
        self._noise_steps = max(1, round(self.noise.period_s / TIMESTEP_S))
        self._steps = 0
        self.place_puck(0.0, 0.0, 0.0, 0.0)
        self.set_person_paddle_target(table.length / 2 - 0.2, 0.0)
        self.data.qpos[self._person_q:self._person_q + 2] = (table.length / 2 - 0.2, 0.0)
        mujoco.mj_forward(m, self.data)

    # -- the model ---------------------------------------------------------------------------------------------

    def _spec(self, urdf: Path, servo_bandwidth: float, person_bandwidth: float) -> mujoco.MjSpec:
        t = self.table
        spec = mujoco.MjSpec.from_file(str(urdf))
        spec.compiler.fusestatic = False  # keep `paddle` (and every frame) a body at its own place
        spec.option.timestep = TIMESTEP_S
        spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
        self._humanoid_spec(spec, urdf)
        world = spec.worldbody
        surface = world.add_geom(name='surface', type=mujoco.mjtGeom.mjGEOM_BOX, size=[t.length / 2, t.width / 2, 0.005],
                                 pos=[0, 0, -0.005], contype=_NO_COLLISION, conaffinity=_NO_COLLISION)
        del surface
        half_t, half_h = t.rim_thickness / 2, t.rim_height / 2
        side = [t.length / 2 + t.rim_thickness, half_t, half_h]
        rims = {'rim_left': ([0, t.width / 2 + half_t, half_h], side), 'rim_right': ([0, -t.width / 2 - half_t, half_h], side)}
        post_length = (t.width / 2 + t.rim_thickness - t.goal_width / 2) / 2
        for end, sign in (('robot', -1), ('person', 1)):
            for part, y_sign in (('left', 1), ('right', -1)):
                rims[f'rim_{end}_{part}'] = ([sign * (t.length / 2 + half_t), y_sign * (t.goal_width / 2 + post_length), half_h],
                                             [half_t, post_length, half_h])
        for name, (pos, size) in rims.items():
            world.add_geom(name=name, type=mujoco.mjtGeom.mjGEOM_BOX, pos=pos, size=size, contype=_RIM_BIT,
                           conaffinity=_NO_COLLISION)
        puck = world.add_body(name='puck', pos=[0, 0, t.puck_height / 2])
        for name, axis in (('puck_x', [1, 0, 0]), ('puck_y', [0, 1, 0])):
            puck.add_joint(name=name, type=mujoco.mjtJoint.mjJNT_SLIDE, axis=axis, damping=t.puck_decay_per_s * t.puck_mass)
        spin_inertia = t.puck_mass * t.puck_radius**2 / 2
        puck.add_joint(name='puck_spin', type=mujoco.mjtJoint.mjJNT_HINGE, axis=[0, 0, 1],
                       damping=t.puck_decay_per_s * spin_inertia)
        puck.add_geom(name='puck', type=mujoco.mjtGeom.mjGEOM_CYLINDER, size=[t.puck_radius, t.puck_height / 2],
                      mass=t.puck_mass, contype=_NO_COLLISION, conaffinity=_NO_COLLISION)
        person = world.add_body(name='person_paddle', pos=[0, 0, 0])
        for axis_name, axis in (('x', [1, 0, 0]), ('y', [0, 1, 0])):
            person.add_joint(name=f'person_{axis_name}', type=mujoco.mjtJoint.mjJNT_SLIDE, axis=axis)
        person.add_geom(name=PERSON_PADDLE, type=mujoco.mjtGeom.mjGEOM_CYLINDER, size=[t.mallet_radius, t.mallet_height / 2],
                        pos=[0, 0, t.mallet_height / 2], mass=t.mallet_mass, contype=_NO_COLLISION, conaffinity=_RIM_BIT)
        kp, kv = t.mallet_mass * person_bandwidth**2, 2 * t.mallet_mass * person_bandwidth
        for axis_name in ('x', 'y'):
            self._add_servo(spec, f'person_{axis_name}', kp, kv)
        solimp = [0.99, 0.99, 0.001, 0.5, 2.0]
        for name in rims:
            spec.add_pair(geomname1=name, geomname2='puck', condim=1, solref=_contact_solref(t.rim_restitution), solimp=solimp)
        for name in (ROBOT_PADDLE, PERSON_PADDLE):
            spec.add_pair(geomname1=name, geomname2='puck', condim=1, solref=_contact_solref(t.mallet_restitution),
                          solimp=solimp)
        return spec

    def _humanoid_spec(self, spec: mujoco.MjSpec, urdf: Path) -> None:
        """The URDF's collision geometry off except the paddle's; servos (gains set after compiling) on every joint."""
        paddle = spec.body('paddle')
        if paddle is None:
            raise ValueError(f'{urdf}: no link named paddle')
        cylinders = [g for g in paddle.geoms if g.type == mujoco.mjtGeom.mjGEOM_CYLINDER]
        if len(cylinders) != 1:
            raise ValueError(f'{urdf}: the paddle link needs exactly one collision cylinder, it has {len(cylinders)}')
        radius = float(cylinders[0].size[0])
        if abs(radius - self.table.mallet_radius) > 1e-6:
            where = self.table.source or 'the table'
            raise ValueError(f'{urdf}: the paddle radius {radius} m is not the mallet radius {self.table.mallet_radius} m '
                             f'of {where}')
        for geom in spec.geoms:
            geom.contype, geom.conaffinity = _NO_COLLISION, _NO_COLLISION
        cylinders[0].name = ROBOT_PADDLE
        cylinders[0].conaffinity = _RIM_BIT
        for body in spec.bodies:
            if body.name != 'world':
                body.gravcomp = 1.0
        for joint in spec.joints:
            joint.actgravcomp = True
            self._add_servo(spec, joint.name, 0.0, 0.0)

    @staticmethod
    def _add_servo(spec: mujoco.MjSpec, joint: str, kp: float, kv: float) -> None:
        """A position actuator kp (target - q) and a velocity actuator kv (target - qd): together a PD servo."""
        for suffix, gain, bias in (('position', kp, [0.0, -kp, 0.0]), ('velocity', kv, [0.0, 0.0, -kv])):
            spec.add_actuator(name=f'{joint}_{suffix}', target=joint, trntype=mujoco.mjtTrn.mjTRN_JOINT,
                              gaintype=mujoco.mjtGain.mjGAIN_FIXED, biastype=mujoco.mjtBias.mjBIAS_AFFINE,
                              gainprm=[gain] + [0.0] * 9, biasprm=bias + [0.0] * 7)

    def _servo_gains(self, bandwidth: float) -> None:
        """Each joint's gains from its own inertia at the rest pose: every joint answers at ``bandwidth``, critically damped."""
        m, d = self.model, self.data
        mujoco.mj_forward(m, d)
        full = np.zeros((m.nv, m.nv))
        mujoco.mj_fullM(m, d, full)
        for name in self.joint_names:
            dof = m.jnt_dofadr[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, name)]
            inertia = full[dof, dof]
            kp, kv = inertia * bandwidth**2, 2 * inertia * bandwidth
            position = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_ACTUATOR, f'{name}_position')
            velocity = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_ACTUATOR, f'{name}_velocity')
            m.actuator_gainprm[position, 0], m.actuator_biasprm[position, 1] = kp, -kp
            m.actuator_gainprm[velocity, 0], m.actuator_biasprm[velocity, 2] = kv, -kv

    # -- commands ----------------------------------------------------------------------------------------------

    @property
    def time_s(self) -> float:
        return self._steps * TIMESTEP_S

    def set_joint_targets(self, q: np.ndarray, qd: np.ndarray) -> None:
        """The servos' position (rad) and velocity (rad/s) set-points, in ``joint_names`` order."""
        q, qd = self._joint_vector(q, 'q'), self._joint_vector(qd, 'qd')
        self.data.ctrl[self._arm_pos_act] = q
        self.data.ctrl[self._arm_vel_act] = qd

    def set_joint_positions(self, q: np.ndarray) -> None:
        """Put the arm at ``q`` at rest and hold it there (a start pose, not a move the servos make)."""
        q = self._joint_vector(q, 'q')
        self.data.qpos[self._arm_q] = q
        self.data.qvel[self._arm_v] = 0.0
        self.set_joint_targets(q, np.zeros_like(q))
        mujoco.mj_forward(self.model, self.data)

    def _joint_vector(self, values: np.ndarray, what: str) -> np.ndarray:
        vector = np.asarray(values, dtype=float)
        if vector.shape != (len(self.joint_names),):
            raise ValueError(f'{what}: expected {len(self.joint_names)} values ({", ".join(self.joint_names)}), '
                             f'got shape {vector.shape}')
        if not np.all(np.isfinite(vector)):
            raise ValueError(f'{what}: not finite: {vector}')
        return vector

    def set_person_paddle_target(self, x: float, y: float, vx: float = 0.0, vy: float = 0.0) -> None:
        """Where the person's hand holds the mallet now (m) and how fast it moves it (m/s)."""
        target = np.array([x, y, vx, vy], dtype=float)
        if not np.all(np.isfinite(target)):
            raise ValueError(f'person paddle target not finite: {target}')
        self.data.ctrl[self._person_act] = target

    def place_puck(self, x: float, y: float, vx: float = 0.0, vy: float = 0.0, spin: float = 0.0) -> None:
        state = np.array([x, y, vx, vy, spin], dtype=float)
        if not np.all(np.isfinite(state)):
            raise ValueError(f'puck state not finite: {state}')
        self.data.qpos[self._puck_q:self._puck_q + 3] = (x, y, 0.0)
        self.data.qvel[self._puck_v:self._puck_v + 3] = (vx, vy, spin)
        self._touching.clear()
        mujoco.mj_forward(self.model, self.data)

    # -- state -------------------------------------------------------------------------------------------------

    def joint_state(self) -> tuple[np.ndarray, np.ndarray]:
        return self.data.qpos[self._arm_q].copy(), self.data.qvel[self._arm_v].copy()

    def puck(self) -> PuckState:
        q, v = self.data.qpos, self.data.qvel
        i, j = self._puck_q, self._puck_v
        return PuckState(float(q[i]), float(q[i + 1]), float(v[j]), float(v[j + 1]), float(v[j + 2]))

    def robot_paddle(self) -> PaddleState:
        position = self.data.xpos[self._paddle_body]
        mujoco.mj_objectVelocity(self.model, self.data, mujoco.mjtObj.mjOBJ_BODY, self._paddle_body, self._velocity, 0)
        return PaddleState(float(position[0]), float(position[1]), float(position[2]), float(self._velocity[3]),
                           float(self._velocity[4]))

    def person_paddle(self) -> PaddleState:
        q, v = self.data.qpos, self.data.qvel
        i, j = self._person_q, self._person_v
        return PaddleState(float(q[i]), float(q[i + 1]), 0.0, float(v[j]), float(v[j + 1]))

    def contacts_since_last(self) -> list[Contact]:
        """The impacts that ended since the last call, oldest first."""
        contacts, self._contacts = self._contacts, []
        return contacts

    # -- stepping ----------------------------------------------------------------------------------------------

    def step(self, duration_s: float) -> None:
        """Advance by ``duration_s``, a whole number of 1 ms steps."""
        steps = round(duration_s / TIMESTEP_S)
        if steps < 0 or abs(steps * TIMESTEP_S - duration_s) > 1e-9:
            raise ValueError(f'step: {duration_s} s is not a whole number of {TIMESTEP_S * 1000:g} ms steps')
        m, d = self.model, self.data
        end = self._steps + steps
        while self._steps < end:
            if self._steps % self._noise_steps == 0 and self.noise.acceleration_sd > 0:
                push = self._rng.normal(0.0, self.noise.acceleration_sd, 2) * self.table.puck_mass
                d.qfrc_applied[self._puck_v:self._puck_v + 2] = push
            bulk = min(end - self._steps, self._noise_steps - self._steps % self._noise_steps, self._free_steps())
            if bulk > 1:
                mujoco.mj_step(m, d, bulk)
                self._steps += bulk
            else:
                before = d.qvel[self._puck_v:self._puck_v + 3].copy()
                mujoco.mj_step(m, d)
                self._steps += 1
                self._watch_contacts(before)

    def _free_steps(self) -> int:
        """How many steps the puck certainly touches no rim and no mallet in (0: step one at a time)."""
        if self._touching:
            return 0
        t, q, v = self.table, self.data.qpos, self.data.qvel
        x, y = q[self._puck_q], q[self._puck_q + 1]
        vx, vy = v[self._puck_v], v[self._puck_v + 1]
        speed = math.hypot(vx, vy)
        ax, ay = abs(x), abs(y)
        if ax > t.length / 2 + t.rim_thickness + t.puck_radius:
            gap = ax - t.length / 2 - t.rim_thickness
        else:
            gap = min(t.width / 2 - ay, max(t.length / 2 - ax, ax - t.length / 2 - t.rim_thickness))
        steps = (gap - t.puck_radius - _CLEARANCE_M) / ((speed + 0.1) * TIMESTEP_S)
        reach = t.puck_radius + t.mallet_radius + _CLEARANCE_M
        px, py = q[self._person_q], q[self._person_q + 1]
        pv = math.hypot(v[self._person_v], v[self._person_v + 1])
        steps = min(steps, (math.hypot(x - px, y - py) - reach) / ((speed + pv + _MALLET_SPEED_MARGIN) * TIMESTEP_S))
        paddle = self.robot_paddle()
        rv = math.hypot(paddle.vx, paddle.vy)
        steps = min(steps, (math.hypot(x - paddle.x, y - paddle.y) - reach) / ((speed + rv + _MALLET_SPEED_MARGIN) * TIMESTEP_S))
        return max(0, min(int(steps), _MAX_BULK_STEPS))

    def _watch_contacts(self, velocity_before: np.ndarray) -> None:
        d = self.data
        now: dict[int, np.ndarray] = {}
        for i in range(d.ncon):
            contact = d.contact[i]  # MuJoCo orders a contact's geoms by type: the puck may be either
            if contact.geom2 == self._puck_geom and contact.geom1 in self._kind_of_geom:
                now[int(contact.geom1)] = contact.frame[:2].copy()
            elif contact.geom1 == self._puck_geom and contact.geom2 in self._kind_of_geom:
                now[int(contact.geom2)] = -contact.frame[:2]
        for geom, normal in now.items():
            touch = self._touching.get(geom)
            if touch is None:
                kind = self._kind_of_geom[geom]
                x, y = self.data.qpos[self._puck_q], self.data.qpos[self._puck_q + 1]
                self._touching[geom] = _Touch(kind, self.time_s - TIMESTEP_S, float(x), float(y), velocity_before[:2].copy(),
                                              self._other_velocity(kind), normal)
            else:
                touch.normal = normal
        for geom in [g for g in self._touching if g not in now]:
            self._release(self._touching.pop(geom))

    def _other_velocity(self, kind: str) -> np.ndarray:
        if kind == PERSON_PADDLE:
            return self.data.qvel[self._person_v:self._person_v + 2].copy()
        if kind == ROBOT_PADDLE:
            paddle = self.robot_paddle()
            return np.array([paddle.vx, paddle.vy])
        return np.zeros(2)

    def _release(self, touch: _Touch) -> None:
        """The impact ended: the rim's tangential retention, the noise, and the record of it."""
        t, v = self.table, self.data.qvel
        normal = touch.normal / (np.linalg.norm(touch.normal) or 1.0)
        other = self._other_velocity(touch.kind)
        relative = v[self._puck_v:self._puck_v + 2] - other
        tangential = relative - float(relative @ normal) * normal
        restitution = t.rim_restitution if touch.kind == RIM else t.mallet_restitution
        normal_speed = restitution * max(0.0, -float((touch.velocity_in - touch.other_velocity) @ normal))
        spin = v[self._puck_v + 2]
        if touch.kind == RIM:
            lost = (1.0 - t.rim_tangential_retention) * tangential
            tangential = tangential - lost
            # The impulse m * lost acts at the contact point, -radius * normal from the centre: it spins the puck.
            arm = -t.puck_radius * normal
            spin -= t.puck_mass * (arm[0] * lost[1] - arm[1] * lost[0]) / (t.puck_mass * t.puck_radius**2 / 2)
        noise = self.noise
        if noise.restitution_sd > 0:
            normal_speed *= max(0.0, 1.0 + self._rng.normal(0.0, noise.restitution_sd))
        relative = normal_speed * normal + tangential
        if noise.angle_sd_rad > 0:
            angle = self._rng.normal(0.0, noise.angle_sd_rad)
            c, s = math.cos(angle), math.sin(angle)
            turned = np.array([c * relative[0] - s * relative[1], s * relative[0] + c * relative[1]])
            if turned @ normal > 0:
                relative = turned
        out = relative + other
        v[self._puck_v:self._puck_v + 3] = (out[0], out[1], spin)
        self._contacts.append(Contact(
            kind=touch.kind, time_s=touch.time_s, x=touch.x, y=touch.y, normal=(float(normal[0]), float(normal[1])),
            velocity_in=(float(touch.velocity_in[0]), float(touch.velocity_in[1])),
            velocity_out=(float(out[0]), float(out[1])),
            other_velocity=(float(touch.other_velocity[0]), float(touch.other_velocity[1]))))
