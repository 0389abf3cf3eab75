"""The air hockey table's physics on MuJoCo: the puck, the rims and goals, both mallets and the humanoid's arm.

The model is built with ``mujoco.MjSpec`` from the humanoid's URDF (``config/hockey/humanoid.urdf``, the file
the arm driver's kinematics read, so the two cannot drift apart) plus the table file:

- The URDF's root link ``table`` is the table frame, fixed to the world; every moving joint of the humanoid
  gets a PD servo: one actuator ``kp (u - q) - kv qd`` whose control is ``u = q_target + (kv / kp) qd_target``,
  which is ``kp (q_target - q) + kv (qd_target - qd)`` exactly, clamped at the URDF's effort by the joint's
  ``actuatorfrcrange``, as the humanoid's servo computer drives its joints. The servo computer compensates
  gravity (``gravcomp``, routed through the actuators so the effort limit holds).
- MuJoCo's URDF import fuses links joined by fixed joints into their parent (``fusestatic``, kept on: a body
  less is a faster step), which moves the ``paddle`` link's cylinder onto ``r_hand`` at its place and drops
  the ``paddle`` frame. So before compiling, a site ``paddle`` is put at the paddle link's origin; fusing
  carries it along (tested against pinocchio's frame pose). The cylinder, ``robot_paddle``, touches the
  puck and the rims only; no other link of the humanoid collides with anything (the arm is above the puck
  when it plays).
- In the MuJoCo model only (the URDF, which pinocchio reads, stays as it is), a link that holds nothing but
  its mass and its joint and whose one child link starts at its own origin is merged into that child: the
  shoulder's three joints and the wrist's three become one body each with three hinges, applied in the
  URDF's order, which is the same kinematics (tested against pinocchio). The dynamics differ only in that
  the small intermediate links' own rotational inertia (1.8e-4 and 2.7e-5 kg m^2, a few per cent of what
  the joints move) now turns with the later joints of the group too.
- The puck slides in the surface's plane (slide x, slide y, hinge z for its spin), so it cannot leave the
  plane; the air cushion's drag is the slide joints' damping (``decay_per_s`` times the mass: exactly
  exponential speed decay). The person's mallet slides in the plane too, pulled to the person's hand by a
  stiff PD actuator. The surface itself touches nothing (nothing rests on it).
- Rims: the side rims are planes (their inner faces; plane against cylinder is MuJoCo's cheapest collision,
  a long box against a cylinder its dearest) for the puck and the person's mallet, which stay in the
  surface's plane; for the robot's paddle, which the arm can lift over a rim and carry outside the table,
  they are boxes on the robot's half. The end rims beside the goals are boxes. Only explicit contact pairs
  collide (puck with rims and mallets, each mallet with the rims it can reach), so no broadphase runs.
  The puck's pairs report contacts up to ``_WATCH_RIM_M`` or ``_WATCH_MALLET_M`` away without any force
  (MuJoCo's ``gap``): while none is reported the puck is at least that far from everything it can hit.

Impacts. MuJoCo's contact pushes the puck off a rim or a mallet (frictionless and stiff, ``_CONTACT``), but a
soft contact's restitution at 1 ms steps varies with where in a step it begins (0.66 to 1.0 measured for a
0.8 spring). So when a contact ends, the puck's velocity relative to the obstacle is set as the identified
impact model says: normal speed out = restitution x normal speed in (in: before the contact began; the
table's rim or mallet restitution), tangential speed x the rim's tangential retention (0.84 at every angle,
which Coulomb friction is not; the impulse that takes it spins the puck), unchanged off a mallet. Then the
impact's noise (restitution and direction jitter). MuJoCo still moves the mallets by the contact's reaction.
Every impact ends as a :class:`Contact` (time, where, velocities in and out) that
:meth:`HockeyPhysics.contacts_since_last` hands on.

Speed. Python per 1 ms step would cost more than MuJoCo's step itself, so :meth:`HockeyPhysics.step` lets
MuJoCo run many steps in one call while the puck cannot reach a rim or a mallet within them (a bound from
the distance MuJoCo reported to the nearest of them and the speeds), and steps one at a time, watching
contacts, only near one. The arrays it reads are views into MuJoCo's data made once.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from xml.etree import ElementTree

import mujoco
import numpy as np

from lfo_primitives_ros.hockey.humanoid import Humanoid
from lfo_primitives_ros.hockey.table import PhysicsNoise, Table

__all__ = ['Contact', 'HockeyPhysics', 'PaddleState', 'PhysicsNoise', 'PuckState']

TIMESTEP_S = 0.001
RIM = 'rim'
ROBOT_PADDLE = 'robot_paddle'
PERSON_PADDLE = 'person_paddle'

_WATCH_RIM_M = 0.05
_WATCH_MALLET_M = 0.1
"""How far from a rim, from a mallet MuJoCo reports the puck (the pairs' gap: no force): the bulk steps' horizon."""
_MALLET_SPEED_BOUND = 10.0
"""m/s no mallet exceeds (the person's hand: 3; the paddle with every joint at its velocity limit: under 10)."""
_MAX_BULK_STEPS = 20
_ROBOT_MALLET_MASS_KG = 0.5
"""The robot's mallet standing in for the arm (``robot_mallet``): about the arm's mass as the puck feels it at the paddle."""
_CLEARANCE_M = 0.003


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
    end). ``other_velocity`` and ``other_velocity_out`` are the mallet's velocity when the contact began and
    ended (zero for a rim): restitution is of the velocity relative to the mallet, which recoils.
    """

    kind: str
    time_s: float
    x: float
    y: float
    normal: tuple[float, float]
    velocity_in: tuple[float, float]
    velocity_out: tuple[float, float]
    other_velocity: tuple[float, float] = (0.0, 0.0)
    other_velocity_out: tuple[float, float] = (0.0, 0.0)


def _merge_coincident_links(xml: str) -> str:
    """MJCF with each body that holds only its inertial and joints, and whose one child body starts at its own
    origin unrotated, merged into that child: the child takes its place and its joints go first, the masses
    combine (parallel axes). The joints' kinematics stay exactly the chain's."""
    root = ElementTree.fromstring(xml)
    merged = True
    while merged:
        merged = False
        for parent in root.iter():
            for body in parent.findall('body'):
                children = body.findall('body')
                extras = [e for e in body if e.tag not in ('body', 'inertial', 'joint')]
                if len(children) != 1 or extras or body.find('inertial') is None:
                    continue
                child = children[0]
                placed = [a for a in ('pos', 'quat', 'euler', 'axisangle', 'xyaxes', 'zaxis') if a in child.attrib]
                if placed or child.find('inertial') is None:
                    continue
                _combine_inertials(body.find('inertial'), child.find('inertial'))
                for attribute in ('pos', 'quat'):
                    if attribute in body.attrib:
                        child.set(attribute, body.get(attribute))
                for k, joint in enumerate(body.findall('joint')):
                    child.insert(k, joint)
                at = list(parent).index(body)
                parent.remove(body)
                parent.insert(at, child)
                merged = True
                break
            if merged:
                break
    return ElementTree.tostring(root, encoding='unicode')


def _combine_inertials(first: ElementTree.Element, second: ElementTree.Element) -> None:
    """``second`` becomes the inertial of both (same frame): mass, centre of mass, inertia about it."""
    parts = []
    for inertial in (first, second):
        mass = float(inertial.get('mass', '0'))
        centre = np.array([float(v) for v in inertial.get('pos', '0 0 0').split()])
        rotation = np.zeros(9)
        mujoco.mju_quat2Mat(rotation, np.array([float(v) for v in inertial.get('quat', '1 0 0 0').split()]))
        rotation = rotation.reshape(3, 3)
        if 'diaginertia' in inertial.attrib:
            inertia = np.diag([float(v) for v in inertial.get('diaginertia').split()])
        else:
            xx, yy, zz, xy, xz, yz = (float(v) for v in inertial.get('fullinertia').split())
            inertia = np.array([[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]])
        parts.append((mass, centre, rotation @ inertia @ rotation.T))
    mass = sum(p[0] for p in parts)
    centre = sum(p[0] * p[1] for p in parts) / mass
    inertia = sum(i + m * (float(r @ r) * np.eye(3) - np.outer(r, r)) for m, c, i in parts for r in [c - centre])
    second.attrib.clear()
    second.set('pos', ' '.join(f'{v:.12g}' for v in centre))
    second.set('mass', f'{mass:.12g}')
    second.set('fullinertia', ' '.join(f'{inertia[i, j]:.12g}' for i, j in ((0, 0), (1, 1), (2, 2), (0, 1), (0, 2), (1, 2))))


@dataclass(slots=True)
class _Touch:
    kind: str
    time_s: float
    x: float
    y: float
    velocity_in: np.ndarray
    other_velocity: np.ndarray
    normal: np.ndarray


_CONTACT = {'condim': 1, 'solref': [-(1200.0**2), -2 * 0.07 * 1200.0], 'solimp': [0.99, 0.99, 0.001, 0.5, 2.0]}
"""Every contact of the puck, the rims and the mallets: frictionless, a stiff spring (2.6 ms half period) that
sends the puck back within 2-3 steps without letting a 10 m/s puck more than ~8 mm into a rim. Negative solref
is direct stiffness and damping of the contact's acceleration, so the bounce does not depend on the masses;
what restitution it gives varies with where in a step the contact begins, which is why the impact's outgoing
normal speed is set when the contact ends."""


class HockeyPhysics:
    """The cell's physics, stepped in whole milliseconds, in the table frame and SI units."""

    def __init__(self, table: Table, *, urdf: str | Path | None, noise: PhysicsNoise | None = None, seed: int = 0,
                 servo_bandwidth_rad_s: float = 150.0, person_bandwidth_rad_s: float = 60.0,
                 robot_mallet: bool = False) -> None:
        if robot_mallet and urdf is not None:
            raise ValueError('the robot plays with the humanoid (urdf) or with a mallet (robot_mallet), not both')
        self._robot_mallet = robot_mallet
        self.table = table
        self.noise = table.noise if noise is None else noise
        self._rng = np.random.default_rng(seed)
        self.humanoid = Humanoid(urdf) if urdf is not None else None
        self.joint_names: tuple[str, ...] = self.humanoid.joint_names if self.humanoid is not None else ()
        spec = self._spec(None if urdf is None else Path(urdf))
        self.model = spec.compile()
        self.data = mujoco.MjData(self.model)
        m, d = self.model, self.data
        self._qpos, self._qvel, self._ctrl = d.qpos, d.qvel, d.ctrl  # views made once: each attribute read costs
        joint = [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, name) for name in self.joint_names]
        servo = [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_ACTUATOR, f'{name}_servo') for name in self.joint_names]
        self._arm_q = self._run(m.jnt_qposadr[joint], 'joint positions')
        self._arm_v = self._run(m.jnt_dofadr[joint], 'joint velocities')
        self._arm_ctrl = self._ctrl[self._run(np.array(servo, dtype=int), 'servos')]
        self._servo_lead_s = 2.0 / servo_bandwidth_rad_s
        """kv / kp of every servo (critically damped): the control is q_target + this x qd_target."""
        if self.humanoid is not None:
            self._servo_gains(servo_bandwidth_rad_s)
        puck_x = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, 'puck_x')
        self._puck_q, self._puck_v = m.jnt_qposadr[puck_x], m.jnt_dofadr[puck_x]
        self._puck_position = self._qpos[self._puck_q:self._puck_q + 2]
        self._puck_velocity = self._qvel[self._puck_v:self._puck_v + 3]
        self._puck_push = d.qfrc_applied[self._puck_v:self._puck_v + 2]
        person_x = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, 'person_x')
        self._person_position = self._qpos[m.jnt_qposadr[person_x]:m.jnt_qposadr[person_x] + 2]
        self._person_velocity = self._qvel[m.jnt_dofadr[person_x]:m.jnt_dofadr[person_x] + 2]
        person = [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_ACTUATOR, f'person_{axis}_servo') for axis in 'xy']
        self._person_ctrl = self._ctrl[self._run(np.array(person, dtype=int), 'person servos')]
        self._person_lead_s = 2.0 / person_bandwidth_rad_s
        self._mallet_gains('person', self.table.mallet_mass, person_bandwidth_rad_s)
        if robot_mallet:
            robot_x = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, 'robot_x')
            self._robot_position = self._qpos[m.jnt_qposadr[robot_x]:m.jnt_qposadr[robot_x] + 2]
            self._robot_velocity = self._qvel[m.jnt_dofadr[robot_x]:m.jnt_dofadr[robot_x] + 2]
            robot = [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_ACTUATOR, f'robot_{axis}_servo') for axis in 'xy']
            self._robot_ctrl = self._ctrl[self._run(np.array(robot, dtype=int), 'robot servos')]
            self._mallet_gains('robot', _ROBOT_MALLET_MASS_KG, servo_bandwidth_rad_s)
        self._paddle_site = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, 'paddle') if urdf is not None else -1
        self._puck_geom = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, 'puck')
        self._kind_of_geom = {mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, name): kind for name, kind in
                              [(ROBOT_PADDLE, ROBOT_PADDLE), (PERSON_PADDLE, PERSON_PADDLE)]}
        for g in range(m.ngeom):
            name = mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_GEOM, g) or ''
            if name.startswith('rim_'):
                self._kind_of_geom[g] = RIM
        self._mallet_geoms = {g for g, kind in self._kind_of_geom.items() if kind != RIM}
        self._touching: dict[int, _Touch] = {}
        self._contacts: list[Contact] = []
        self._velocity = np.zeros(6)
        self._noise_steps = max(1, round(self.noise.period_s / TIMESTEP_S))
        self._steps = 0
        self.place_puck(0.0, 0.0, 0.0, 0.0)
        self.set_person_paddle_target(table.length / 2 - 0.2, 0.0)
        self._person_position[:] = (table.length / 2 - 0.2, 0.0)
        mujoco.mj_forward(m, self.data)

    @staticmethod
    def _run(addresses: np.ndarray, what: str) -> slice:
        """The addresses as one slice: a slice of a view is a view, and reading it costs less than indexing."""
        if len(addresses) and not np.array_equal(addresses, np.arange(addresses[0], addresses[0] + len(addresses))):
            raise ValueError(f'the model\'s {what} are not one run in joint order: {addresses}')
        return slice(int(addresses[0]), int(addresses[0]) + len(addresses)) if len(addresses) else slice(0, 0)

    # -- the model ---------------------------------------------------------------------------------------------

    def _spec(self, urdf: Path | None) -> mujoco.MjSpec:
        t = self.table
        spec = self._humanoid_spec(urdf) if urdf is not None else mujoco.MjSpec()
        spec.option.timestep = TIMESTEP_S
        spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
        world = spec.worldbody
        world.add_geom(name='surface', type=mujoco.mjtGeom.mjGEOM_BOX, size=[t.length / 2, t.width / 2, 0.005],
                       pos=[0, 0, -0.005], contype=0, conaffinity=0)
        half_t, half_h = t.rim_thickness / 2, t.rim_height / 2
        for side, sign in (('left', 1), ('right', -1)):  # the faces, normals into the table (zaxis)
            world.add_geom(name=f'rim_{side}', type=mujoco.mjtGeom.mjGEOM_PLANE, pos=[0, sign * t.width / 2, half_h],
                           zaxis=[0, -sign, 0], size=[t.length / 2 + t.rim_thickness, half_h, 0.001], contype=0,
                           conaffinity=0)
        post_length = (t.width / 2 + t.rim_thickness - t.goal_width / 2) / 2
        for end, sign in (('robot', -1), ('person', 1)):
            for part, y_sign in (('left', 1), ('right', -1)):
                world.add_geom(name=f'rim_{end}_{part}', type=mujoco.mjtGeom.mjGEOM_BOX,
                               pos=[sign * (t.length / 2 + half_t), y_sign * (t.goal_width / 2 + post_length), half_h],
                               size=[half_t, post_length, half_h], contype=0, conaffinity=0)
        puck = world.add_body(name='puck', pos=[0, 0, t.puck_height / 2])
        for name, axis in (('puck_x', [1, 0, 0]), ('puck_y', [0, 1, 0])):
            puck.add_joint(name=name, type=mujoco.mjtJoint.mjJNT_SLIDE, axis=axis, damping=t.puck_decay_per_s * t.puck_mass)
        spin_inertia = t.puck_mass * t.puck_radius**2 / 2
        puck.add_joint(name='puck_spin', type=mujoco.mjtJoint.mjJNT_HINGE, axis=[0, 0, 1],
                       damping=t.puck_decay_per_s * spin_inertia)
        puck.add_geom(name='puck', type=mujoco.mjtGeom.mjGEOM_CYLINDER, size=[t.puck_radius, t.puck_height / 2],
                      mass=t.puck_mass, contype=0, conaffinity=0)
        self._add_mallet(spec, 'person', PERSON_PADDLE, t.mallet_mass)
        if self._robot_mallet:
            self._add_mallet(spec, 'robot', ROBOT_PADDLE, _ROBOT_MALLET_MASS_KG)
        rims = ['rim_left', 'rim_right'] + [f'rim_{end}_{part}' for end in ('robot', 'person') for part in ('left', 'right')]
        mallets = [PERSON_PADDLE] + ([ROBOT_PADDLE] if urdf is not None or self._robot_mallet else [])
        for other in rims + mallets:
            spec.add_pair(geomname1=other, geomname2='puck', gap=_WATCH_RIM_M if other in rims else _WATCH_MALLET_M, **_CONTACT)
        for rim in ['rim_left', 'rim_right', 'rim_person_left', 'rim_person_right']:
            spec.add_pair(geomname1=rim, geomname2=PERSON_PADDLE, **_CONTACT)
        if urdf is not None:
            for rim in ['rim_left_arm', 'rim_right_arm', 'rim_robot_left', 'rim_robot_right']:
                spec.add_pair(geomname1=rim, geomname2=ROBOT_PADDLE, **_CONTACT)
        elif self._robot_mallet:
            for rim in ['rim_left', 'rim_right', 'rim_robot_left', 'rim_robot_right']:
                spec.add_pair(geomname1=rim, geomname2=ROBOT_PADDLE, **_CONTACT)
        return spec

    def _add_mallet(self, spec: mujoco.MjSpec, player: str, geom: str, mass: float) -> None:
        """A mallet sliding in the surface's plane (``<player>_x``, ``<player>_y``), pulled by a PD servo on each axis."""
        t = self.table
        body = spec.worldbody.add_body(name=geom, pos=[0, 0, 0])
        for axis_name, axis in (('x', [1, 0, 0]), ('y', [0, 1, 0])):
            body.add_joint(name=f'{player}_{axis_name}', type=mujoco.mjtJoint.mjJNT_SLIDE, axis=axis)
        body.add_geom(name=geom, type=mujoco.mjtGeom.mjGEOM_CYLINDER, size=[t.mallet_radius, t.mallet_height / 2],
                      pos=[0, 0, t.mallet_height / 2], mass=mass, contype=0, conaffinity=0)
        for axis_name in ('x', 'y'):
            self._add_servo(spec, f'{player}_{axis_name}')

    def _humanoid_spec(self, urdf: Path) -> mujoco.MjSpec:
        """The URDF with collision geometry off except the paddle's, a servo on every joint (gains set after
        compiling), serial links with coincident origins merged; and the side rims the paddle can hit."""
        spec = mujoco.MjSpec.from_file(str(urdf))
        spec.compiler.fusestatic = True  # links on fixed joints merge into their parents: fewer bodies to step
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
        cylinders[0].name = ROBOT_PADDLE
        cylinders[0].contype, cylinders[0].conaffinity = 0, 0
        for geom in list(spec.geoms):  # every other geom goes: nothing else of the humanoid collides or is drawn here
            if geom.name != ROBOT_PADDLE:
                spec.delete(geom)
        spec.compiler.discardvisual = False  # the paddle collides through its contact pairs only: contype 0 would make it visual
        paddle.add_site(name='paddle')  # the paddle frame, kept when fusestatic merges the link into r_hand
        for body in spec.bodies:
            if body.name != 'world':
                body.gravcomp = 1.0
        for joint in spec.joints:
            joint.actgravcomp = True
            self._add_servo(spec, joint.name)
        merged = mujoco.MjSpec.from_string(_merge_coincident_links(spec.to_xml()))
        t = self.table
        half_t, half_h = t.rim_thickness / 2, t.rim_height / 2
        for side, sign in (('left', 1), ('right', -1)):  # the robot's half of each side rim
            merged.worldbody.add_geom(name=f'rim_{side}_arm', type=mujoco.mjtGeom.mjGEOM_BOX, contype=0, conaffinity=0,
                                      pos=[-(t.length / 2 + t.rim_thickness) / 2, sign * (t.width / 2 + half_t), half_h],
                                      size=[(t.length / 2 + t.rim_thickness) / 2, half_t, half_h])
        return merged

    @staticmethod
    def _add_servo(spec: mujoco.MjSpec, joint: str) -> None:
        """A PD servo ``kp (u - q) - kv qd`` on the joint (gains set after compiling)."""
        spec.add_actuator(name=f'{joint}_servo', target=joint, trntype=mujoco.mjtTrn.mjTRN_JOINT,
                          gaintype=mujoco.mjtGain.mjGAIN_FIXED, biastype=mujoco.mjtBias.mjBIAS_AFFINE,
                          gainprm=[0.0] * 10, biasprm=[0.0] * 10)

    def _set_gains(self, actuator: str, kp: float, kv: float) -> None:
        a = mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_ACTUATOR, actuator)
        self.model.actuator_gainprm[a, 0] = kp
        self.model.actuator_biasprm[a, 1:3] = (-kp, -kv)

    def _servo_gains(self, bandwidth: float) -> None:
        """Each joint's gains from its own inertia with every joint mid-range (a playing pose; at zero the arm hangs,
        and the shoulder's yaw turns it about its own length): each joint answers at ``bandwidth``, critically damped."""
        m, d = self.model, self.data
        ids = [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, n) for n in self.joint_names]
        self._qpos[self._arm_q] = m.jnt_range[ids].mean(axis=1)
        mujoco.mj_forward(m, d)
        full = np.zeros((m.nv, m.nv))
        mujoco.mj_fullM(m, d, full)
        for name, dof in zip(self.joint_names, range(self._arm_v.start, self._arm_v.stop), strict=True):
            inertia = full[dof, dof]
            self._set_gains(f'{name}_servo', inertia * bandwidth**2, 2 * inertia * bandwidth)
        self._qpos[self._arm_q] = 0.0

    def _mallet_gains(self, player: str, mass: float, bandwidth: float) -> None:
        for axis in 'xy':
            self._set_gains(f'{player}_{axis}_servo', mass * bandwidth**2, 2 * mass * bandwidth)

    # -- commands ----------------------------------------------------------------------------------------------

    @property
    def time_s(self) -> float:
        return self._steps * TIMESTEP_S

    def set_joint_targets(self, q: np.ndarray, qd: np.ndarray) -> None:
        """The servos' position (rad) and velocity (rad/s) set-points, in ``joint_names`` order."""
        q, qd = np.asarray(q, dtype=float), np.asarray(qd, dtype=float)
        control = q + self._servo_lead_s * qd
        # A NaN or inf in q or qd is one in the control, and so in its dot product: one check on the good path.
        if q.shape != self._arm_ctrl.shape or qd.shape != q.shape or not math.isfinite(control.dot(control)):
            self._joint_vector(q, 'q')
            self._joint_vector(qd, 'qd')
            raise ValueError(f'joint targets too large: q {q}, qd {qd}')
        self._arm_ctrl[:] = control

    def set_joint_positions(self, q: np.ndarray) -> None:
        """Put the arm at ``q`` at rest and hold it there (a start pose, not a move the servos make)."""
        q = self._joint_vector(q, 'q')
        self._qpos[self._arm_q] = q
        self._qvel[self._arm_v] = 0.0
        self.set_joint_targets(q, np.zeros_like(q))
        mujoco.mj_forward(self.model, self.data)

    def _joint_vector(self, values: np.ndarray, what: str) -> np.ndarray:
        vector = np.asarray(values, dtype=float)
        if vector.shape != (len(self.joint_names),):
            raise ValueError(f'{what}: expected {len(self.joint_names)} values ({", ".join(self.joint_names)}), '
                             f'got shape {vector.shape}')
        if not math.isfinite(float(vector.sum())):  # NaN and inf carry into the sum: one check, not one per value
            raise ValueError(f'{what}: not finite: {vector}')
        return vector

    def set_person_paddle_target(self, x: float, y: float, vx: float = 0.0, vy: float = 0.0) -> None:
        """Where the person's hand holds the mallet now (m) and how fast it moves it (m/s)."""
        if not math.isfinite(x + y + vx + vy):
            raise ValueError(f'person paddle target not finite: {(x, y, vx, vy)}')
        lead = self._person_lead_s
        self._person_ctrl[:] = (x + lead * vx, y + lead * vy)

    def place_puck(self, x: float, y: float, vx: float = 0.0, vy: float = 0.0, spin: float = 0.0) -> None:
        state = np.array([x, y, vx, vy, spin], dtype=float)
        if not np.all(np.isfinite(state)):
            raise ValueError(f'puck state not finite: {state}')
        self._puck_position[:] = (x, y)
        self._qpos[self._puck_q + 2] = 0.0
        self._puck_velocity[:] = (vx, vy, spin)
        self._touching.clear()
        mujoco.mj_forward(self.model, self.data)

    # -- state -------------------------------------------------------------------------------------------------

    def joint_state(self) -> tuple[np.ndarray, np.ndarray]:
        return self._qpos[self._arm_q].copy(), self._qvel[self._arm_v].copy()

    def puck(self) -> PuckState:
        x, y = self._puck_position.tolist()
        vx, vy, spin = self._puck_velocity.tolist()
        return PuckState(x, y, vx, vy, spin)

    def set_robot_paddle_target(self, x: float, y: float, vx: float = 0.0, vy: float = 0.0) -> None:
        """Where the robot's mallet (``robot_mallet``) should be (m) and how it moves (m/s): its servos track it."""
        if not self._robot_mallet:
            raise RuntimeError('the robot plays with the humanoid here: command its joints')
        if not math.isfinite(x + y + vx + vy):
            raise ValueError(f'robot paddle target not finite: {(x, y, vx, vy)}')
        lead = self._servo_lead_s
        self._robot_ctrl[:] = (x + lead * vx, y + lead * vy)

    def place_robot_paddle(self, x: float, y: float) -> None:
        """Put the robot's mallet at (x, y) at rest, held there."""
        self._robot_position[:] = (x, y)
        self._robot_velocity[:] = 0.0
        self.set_robot_paddle_target(x, y)
        mujoco.mj_forward(self.model, self.data)

    def robot_paddle(self) -> PaddleState:
        if self._robot_mallet:
            x, y = self._robot_position.tolist()
            vx, vy = self._robot_velocity.tolist()
            return PaddleState(x, y, 0.0, vx, vy)
        if self._paddle_site < 0:
            raise RuntimeError('no humanoid in this model (urdf=None): it has no robot paddle')
        position = self.data.site_xpos[self._paddle_site]
        mujoco.mj_objectVelocity(self.model, self.data, mujoco.mjtObj.mjOBJ_SITE, self._paddle_site, self._velocity, 0)
        return PaddleState(float(position[0]), float(position[1]), float(position[2]), float(self._velocity[3]),
                           float(self._velocity[4]))

    def person_paddle(self) -> PaddleState:
        x, y = self._person_position.tolist()
        vx, vy = self._person_velocity.tolist()
        return PaddleState(x, y, 0.0, vx, vy)

    @property
    def touching(self) -> bool:
        """Whether an impact of the puck is going on (it is handed on as a :class:`Contact` once it ends)."""
        return bool(self._touching)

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
        now, end = self._steps, self._steps + steps
        push_sd = self.noise.acceleration_sd
        while now < end:
            into_period = now % self._noise_steps
            if into_period == 0 and push_sd > 0:
                self._puck_push[:] = self._rng.normal(0.0, push_sd, 2) * self.table.puck_mass
            bulk = min(end - now, self._noise_steps - into_period, self._free_steps())
            if bulk > 1:
                mujoco.mj_step(m, d, bulk)
                now += bulk
            else:
                before = self._puck_velocity.copy()
                mujoco.mj_step(m, d)
                now += 1
                self._steps = now
                if d.ncon or self._touching:
                    self._watch_contacts(before)
        self._steps = now

    def _free_steps(self) -> int:
        """How many steps the puck certainly touches no rim and no mallet in (0: step one at a time).

        MuJoCo's contacts are of the positions one step back (a step detects, then moves), so k steps are free
        while k + 1 steps at the closing speed stay short of the distance. The puck's pairs report every rim
        nearer than ``_WATCH_RIM_M`` and every mallet nearer than ``_WATCH_MALLET_M``; a rim closes at the
        puck's speed, a mallet at most ``_MALLET_SPEED_BOUND`` faster (a reported contact likewise)."""
        if self._touching:
            return 0
        vx, vy, _ = self._puck_velocity.tolist()
        speed = math.hypot(vx, vy)
        steps = min((_WATCH_RIM_M - _CLEARANCE_M) / (speed + 1e-3),
                    (_WATCH_MALLET_M - _CLEARANCE_M) / (speed + _MALLET_SPEED_BOUND))
        if self.data.ncon:
            contacts, puck, mallets = self.data.contact, self._puck_geom, self._mallet_geoms
            for (first, second), distance in zip(contacts.geom.tolist(), contacts.dist.tolist(), strict=True):
                if puck in (first, second):
                    closing = speed + _MALLET_SPEED_BOUND if first in mallets or second in mallets else speed
                    steps = min(steps, (distance - _CLEARANCE_M) / (closing + 1e-3))
        return max(0, min(int(steps / TIMESTEP_S) - 1, _MAX_BULK_STEPS))

    def _watch_contacts(self, velocity_before: np.ndarray) -> None:
        d = self.data
        now: dict[int, np.ndarray] = {}
        if d.ncon:
            contacts = d.contact  # MuJoCo orders a contact's geoms by type: the puck may be either
            geoms, distances = contacts.geom.tolist(), contacts.dist.tolist()
            for (first, second), distance, frame in zip(geoms, distances, contacts.frame, strict=True):
                if distance >= 0.0:  # reported from within the pair's gap, not touching
                    continue
                if second == self._puck_geom and first in self._kind_of_geom:
                    now[first] = frame[:2].copy()
                elif first == self._puck_geom and second in self._kind_of_geom:
                    now[second] = -frame[:2]
        for geom, normal in now.items():
            touch = self._touching.get(geom)
            if touch is None:
                kind = self._kind_of_geom[geom]
                x, y = self._puck_position.tolist()
                self._touching[geom] = _Touch(kind, self.time_s - TIMESTEP_S, x, y, velocity_before[:2].copy(),
                                              self._other_velocity(kind), normal)
            else:
                touch.normal = normal
        for geom in [g for g in self._touching if g not in now]:
            self._release(self._touching.pop(geom))

    def _other_velocity(self, kind: str) -> np.ndarray:
        if kind == PERSON_PADDLE:
            return self._person_velocity.copy()
        if kind == ROBOT_PADDLE:
            paddle = self.robot_paddle()
            return np.array([paddle.vx, paddle.vy])
        return np.zeros(2)

    def _release(self, touch: _Touch) -> None:
        """The impact ended: the rim's tangential retention, the noise, and the record of it."""
        t, v = self.table, self._qvel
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
            other_velocity=(float(touch.other_velocity[0]), float(touch.other_velocity[1])),
            other_velocity_out=(float(other[0]), float(other[1]))))
