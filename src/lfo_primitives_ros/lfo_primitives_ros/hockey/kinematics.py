"""The arm's kinematics for air hockey: the paddle's pose and velocity, and joints that put it flat on the table.

The paddle is a cylinder, so turning it about its own axis changes nothing: a paddle target is five
numbers (its position and its axis pointing up), and the seven-joint arm has two joints to spare.
:meth:`ArmKinematics.solve` spends them on a posture (the null space of the task pulls the joints to
the middle of their ranges) while damped least squares drives the paddle to the target; every step is
clipped into the joints' 95 % position limits, so no solution it returns is outside them. It starts from
the joints it is given (at 500 Hz the previous solution, a step of a few millimetres away: one or two
iterations) and restarts from spread-out seeds only when that fails, so it stays fast in play and still
finds the far corners.

Where the arm can put the paddle flat is a small part of the robot's half: the shoulder is behind the
goal and the upper arm and forearm are 0.32 and 0.30 m. :class:`Reachability` maps it once from the
model on a grid (one IK solve per node, each seeded from its neighbour's solution) and keeps the cells
whose four corners and their neighbours are all reachable; that union of cells is the reachable
workspace, because it is what the arm has been shown to reach with margin (a grid step from where the
arm's reach ends, where it is stretched or folded near a singular posture), and a target outside it is moved to its nearest
point (:meth:`Reachability.clamp`).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from lfo_primitives_ros.hockey.humanoid import ARM_JOINTS, Humanoid, JointLimits

__all__ = ['ArmKinematics', 'IkParams', 'IkResult', 'PaddleState', 'Reachability']

_LIFT_M = 0.15
_ON_EDGE_M = 1e-9
"""A point this close to a reachable cell is in it (a clamped point lands on an edge, give or take rounding)."""


@dataclass(frozen=True, slots=True, kw_only=True)
class IkParams:
    height_m: float = 0.0
    """Where the paddle frame (the centre of the paddle's bottom face) is held above the table surface."""
    position_tolerance_m: float = 2e-4
    """A solve is done when the paddle is this close to its target (the promise is 1 mm)..."""
    tilt_tolerance_rad: float = math.radians(0.3)
    """...and its axis this close to vertical (the promise is 2 degrees)."""
    damping: float = 0.02
    """Damped least squares' lambda: keeps steps bounded near singular postures."""
    posture_gain: float = 0.2
    """How strongly the spare joints are pulled to the middle of their ranges, per iteration."""
    max_step_rad: float = 0.3
    """The largest change of any joint in one iteration, so a far target is approached, not jumped to."""
    iterations: int = 40
    restarts: int = 6
    """Extra seeds tried when the given one does not converge."""
    limit_fraction: float = 0.95
    """Solutions stay inside this fraction of every joint's position range."""


@dataclass(frozen=True, slots=True)
class IkResult:
    q: np.ndarray
    """Arm joints (ARM_JOINTS order); the best found even when not reached."""
    reached: bool
    error_m: float
    """Distance of the paddle from its target at ``q``."""
    tilt_rad: float
    iterations: int


@dataclass(frozen=True, slots=True)
class PaddleState:
    position: np.ndarray
    """The paddle frame's origin in the table frame (m)."""
    rotation: np.ndarray
    """The paddle frame's orientation in the table frame."""
    linear_velocity: np.ndarray
    """In the table frame (m/s)."""
    angular_velocity: np.ndarray

    @property
    def tilt_rad(self) -> float:
        """The angle between the paddle's axis and the table's up."""
        return float(math.acos(max(-1.0, min(1.0, self.rotation[2, 2]))))


class ArmKinematics:
    """Forward and inverse kinematics of the playing arm's paddle, from the humanoid's model."""

    def __init__(self, humanoid: Humanoid, params: IkParams | None = None) -> None:
        self.humanoid = humanoid
        self.params = p = params or IkParams()
        self._model = humanoid.model
        self._data = self._model.createData()
        self._paddle = humanoid.frame_id('paddle')
        self._arm = humanoid.index(ARM_JOINTS)
        self.limits: JointLimits = humanoid.limits(ARM_JOINTS).shrunk(p.limit_fraction)
        """The limits every solution keeps (95 % of the URDF's ranges)."""
        self._lower, self._upper = self.limits.lower, self.limits.upper
        self._middle = (self._lower + self._upper) / 2
        self._q = np.zeros(self._model.nq)
        rng = np.random.default_rng(0)
        self._seeds = [self._middle.copy()] + [rng.uniform(self._lower, self._upper) for _ in range(p.restarts - 1)]
        self.rest = self._rest_posture()
        """A posture with the paddle flat in the middle of the reachable area: where a search starts."""
        self.lifted = self._rest_posture(_LIFT_M)
        """The rest posture with the paddle lifted flat above its place: the way onto the table from below its edge."""

    def _rest_posture(self, lift_m: float = 0.0) -> np.ndarray:
        best = None
        for seed in self._seeds:
            result = self._descend(np.array([-0.75, -0.1, self.params.height_m + lift_m]), seed, 200, self.params.posture_gain)
            if best is None or result.error_m + result.tilt_rad < best.error_m + best.tilt_rad:
                best = result
        assert best is not None
        return best.q

    def reach(self) -> tuple[np.ndarray, float]:
        """The shoulder's position and the farthest the paddle gets from it (a bound: nothing beyond is reachable).

        Sampled from the model, with 5 % margin, so that mapping the workspace need not try targets the
        arm could not touch with any posture.
        """
        rng = np.random.default_rng(1)
        model, data = self._model, self._data
        shoulder_joint = self._model.joints[self._model.getJointId(ARM_JOINTS[0])].id
        farthest = 0.0
        for _ in range(2000):
            pin.forwardKinematics(model, data, self._full(rng.uniform(self._lower, self._upper)))
            farthest = max(farthest, float(np.linalg.norm(pin.updateFramePlacement(model, data, self._paddle).translation
                                                          - data.oMi[shoulder_joint].translation)))
        return data.oMi[shoulder_joint].translation.copy(), farthest * 1.05

    def _full(self, arm_q: np.ndarray) -> np.ndarray:
        self._q[self._arm] = arm_q
        return self._q

    def paddle_pose(self, arm_q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Rotation and position of the paddle in the table frame."""
        model, data = self._model, self._data
        pin.forwardKinematics(model, data, self._full(np.asarray(arm_q, dtype=float)))
        placement = pin.updateFramePlacement(model, data, self._paddle)
        return placement.rotation.copy(), placement.translation.copy()

    def paddle_state(self, arm_q: np.ndarray, arm_qd: np.ndarray) -> PaddleState:
        """The paddle's pose and its velocity in the table frame (from the joints' velocities)."""
        model, data = self._model, self._data
        q = self._full(np.asarray(arm_q, dtype=float)).copy()
        v = np.zeros(model.nv)
        v[self._arm] = arm_qd
        pin.forwardKinematics(model, data, q, v)
        placement = pin.updateFramePlacement(model, data, self._paddle)
        twist = pin.getFrameVelocity(model, data, self._paddle, pin.LOCAL_WORLD_ALIGNED)
        return PaddleState(position=placement.translation.copy(), rotation=placement.rotation.copy(),
                           linear_velocity=twist.linear.copy(), angular_velocity=twist.angular.copy())

    def flat_task(self, arm_q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The paddle's planar, height and tilt rates per joint rate (5 x 7: vx, vy, vz, wx, wy) and how far it is off.

        The error (5) is what :meth:`solve` drives to zero: (0, 0, height below its plane, the two
        rotation rates that turn the axis up), so ``jacobian @ qd = error / t`` is a joint rate that
        takes the paddle back to flat on its plane in ``t`` while moving it along the table as asked.
        """
        model, data, frame = self._model, self._data, self._paddle
        jacobian = pin.computeFrameJacobian(model, data, self._full(np.asarray(arm_q, dtype=float)), frame,
                                            pin.LOCAL_WORLD_ALIGNED)
        placement = data.oMf[frame]
        axis = placement.rotation[:, 2]
        error = np.array([0.0, 0.0, self.params.height_m - placement.translation[2], axis[1], -axis[0]])
        return np.vstack((jacobian[:3, self._arm], jacobian[3:5, self._arm])), error

    def solve(self, x: float, y: float, seed_q: Sequence[float] | np.ndarray | None = None, *,
              restarts: int | None = None, posture_gain: float | None = None, refine: bool = False) -> IkResult:
        """Joints that put the paddle flat at (x, y) on the table, from ``seed_q`` (then up to ``restarts`` other seeds).

        ``refine``: take at least one step even from a seed already within tolerance, as tracking does
        (at 500 Hz the target moves less than the tolerance per tick, and must not be followed in jumps).
        """
        target = np.array([x, y, self.params.height_m])
        if not (math.isfinite(x) and math.isfinite(y)):
            return IkResult(self.rest.copy(), False, math.inf, math.inf, 0)
        gain = self.params.posture_gain if posture_gain is None else posture_gain
        first = self._descend(target, np.asarray(seed_q, dtype=float) if seed_q is not None else self.rest,
                              self.params.iterations, gain, refine)
        if first.reached:
            return first
        best, used = first, first.iterations
        seeds = (self.rest, *self._seeds)
        for seed in seeds[:self.params.restarts if restarts is None else restarts]:
            result = self._descend(target, seed, self.params.iterations, self.params.posture_gain)
            used += result.iterations
            if result.reached:
                return IkResult(result.q, True, result.error_m, result.tilt_rad, used)
            if result.error_m < best.error_m:
                best = result
        return IkResult(best.q, False, best.error_m, best.tilt_rad, used)

    def reachable(self, x: float, y: float, seed_q: np.ndarray | None = None) -> bool:
        """Whether the paddle can be put flat at (x, y) within the joints' 95 % limits."""
        return self.solve(x, y, seed_q).reached

    def _descend(self, target: np.ndarray, seed: np.ndarray, iterations: int, posture_gain: float,
                 refine: bool = False) -> IkResult:
        """Damped least squares on position and the axis's tilt, posture in the null space, clipped to the limits."""
        p = self.params
        model, data, frame, arm = self._model, self._data, self._paddle, self._arm
        lower, upper, middle = self._lower, self._upper, self._middle
        damping = p.damping ** 2 * np.eye(5)
        identity = np.eye(len(arm))
        singular = 1e-9 * np.eye(5)
        q = np.clip(seed, lower, upper)
        full = self._q
        error = np.zeros(5)
        distance = tilt = math.inf
        for iteration in range(iterations + 1):
            full[arm] = q
            jacobian = pin.computeFrameJacobian(model, data, full, frame, pin.LOCAL_WORLD_ALIGNED)
            placement = data.oMf[frame]
            axis = placement.rotation[:, 2]
            error[:3] = target - placement.translation
            # The rotation that turns the axis up is axis x up = (a_y, -a_x, 0): the world x and y rates.
            error[3], error[4] = axis[1], -axis[0]
            distance = math.sqrt(error[0] ** 2 + error[1] ** 2 + error[2] ** 2)
            tilt = math.acos(max(-1.0, min(1.0, axis[2])))
            if distance <= p.position_tolerance_m and tilt <= p.tilt_tolerance_rad and (iteration or not refine):
                return IkResult(q, True, distance, tilt, iteration)
            if iteration == iterations:
                break
            task = np.vstack((jacobian[:3, arm], jacobian[3:5, arm]))
            # The posture moves in the exact null space (the damped inverse's would leak into the task and
            # leave a steady error near singular postures).
            step = task.T @ np.linalg.solve(task @ task.T + damping, error)
            step += (identity - task.T @ np.linalg.solve(task @ task.T + singular, task)) @ ((middle - q) * posture_gain)
            largest = np.max(np.abs(step))
            if largest > p.max_step_rad:
                step *= p.max_step_rad / largest
            q = np.clip(q + step, lower, upper)
        return IkResult(q, False, distance, tilt, iterations)


class Reachability:
    """Where the paddle can be put flat: grid cells of the table whose four corners the IK reached, with a node's margin.

    Made once from the model (:meth:`compute`), over a rectangle of the table (the robot's half less
    the rims' clearance). ``cells`` are the (x0, y0) lower corners of the reachable cells of side
    ``spacing``; :meth:`contains` and :meth:`clamp` are exact for that union of squares.
    """

    def __init__(self, x_range: tuple[float, float], y_range: tuple[float, float], spacing: float,
                 reached: np.ndarray, postures: np.ndarray) -> None:
        self.x_range, self.y_range, self.spacing = x_range, y_range, spacing
        self.xs = np.arange(x_range[0], x_range[1] + spacing / 2, spacing)
        self.ys = np.arange(y_range[0], y_range[1] + spacing / 2, spacing)
        self.reached = reached
        """reached[i, j]: the paddle was put flat at (xs[i], ys[j])."""
        self.postures = postures
        """The joints found at each reached node (a seed near any point of its cells)."""
        # One node in from where the arm's reach ends (not from the rectangle's sides, the rims'): there the arm
        # is stretched out or folded in, near a singular posture, and cannot follow the paddle's path.
        padded = np.pad(reached, 1, constant_values=True)
        inner = reached.copy()
        for di in (-1, 0, 1):
            for dj in (-1, 0, 1):
                inner &= padded[1 + di:padded.shape[0] - 1 + di, 1 + dj:padded.shape[1] - 1 + dj]
        full = inner[:-1, :-1] & inner[1:, :-1] & inner[:-1, 1:] & inner[1:, 1:]
        i, j = np.nonzero(full)
        self.cells = np.column_stack((self.xs[i], self.ys[j]))
        self._cell_index = np.column_stack((i, j))
        self._full: list[list[bool]] = full.tolist()
        """Whether each grid square is a reachable cell, as lists: :meth:`clamp` looks one up every driver tick."""
        if not len(self.cells):
            raise ValueError('the arm reaches no cell of the table with the paddle flat')

    @classmethod
    def compute(cls, kinematics: ArmKinematics, x_range: tuple[float, float], y_range: tuple[float, float],
                spacing: float = 0.02) -> Reachability:
        """One IK solve per grid node, in serpentine order so each is seeded from its neighbour's joints."""
        xs = np.arange(x_range[0], x_range[1] + spacing / 2, spacing)
        ys = np.arange(y_range[0], y_range[1] + spacing / 2, spacing)
        reached = np.zeros((len(xs), len(ys)), dtype=bool)
        postures = np.zeros((len(xs), len(ys), len(ARM_JOINTS)))
        seed = kinematics.rest
        shoulder, reach = kinematics.reach()
        for i, x in enumerate(xs):
            order = range(len(ys)) if i % 2 == 0 else range(len(ys) - 1, -1, -1)
            for j in order:
                if math.dist((x, ys[j], kinematics.params.height_m), shoulder) > reach:
                    continue
                result = kinematics.solve(float(x), float(ys[j]), seed, restarts=1)
                reached[i, j] = result.reached
                postures[i, j] = result.q
                if result.reached:
                    seed = result.q
        return cls(x_range, y_range, spacing, reached, postures)

    def contains(self, x: float, y: float) -> bool:
        return self._in_a_cell(x, y) or bool(np.min(self._cell_distance(x, y)) <= _ON_EDGE_M)

    def _in_a_cell(self, x: float, y: float) -> bool:
        """Whether (x, y) is inside the reachable cell its grid square is (the common case in play: no search)."""
        i = math.floor((x - self.x_range[0]) / self.spacing)
        j = math.floor((y - self.y_range[0]) / self.spacing)
        return 0 <= i < len(self._full) and 0 <= j < len(self._full[0]) and self._full[i][j]

    def _cell_distance(self, x: float, y: float) -> np.ndarray:
        dx = np.maximum(0.0, np.maximum(self.cells[:, 0] - x, x - self.cells[:, 0] - self.spacing))
        dy = np.maximum(0.0, np.maximum(self.cells[:, 1] - y, y - self.cells[:, 1] - self.spacing))
        return np.hypot(dx, dy)

    def clamp(self, x: float, y: float) -> tuple[float, float, bool]:
        """The nearest point of the reachable workspace to (x, y), and whether it had to be moved."""
        if self._in_a_cell(x, y):
            return x, y, False
        distance = self._cell_distance(x, y)
        nearest = int(np.argmin(distance))
        if distance[nearest] <= _ON_EDGE_M:
            return x, y, False
        x0, y0 = self.cells[nearest]
        return (min(max(x, float(x0)), float(x0) + self.spacing), min(max(y, float(y0)), float(y0) + self.spacing), True)

    def seed(self, x: float, y: float) -> np.ndarray:
        """The joints found at the reached node nearest (x, y): a seed for a solve far from the last one."""
        i = int(np.clip(round((x - self.x_range[0]) / self.spacing), 0, len(self.xs) - 1))
        j = int(np.clip(round((y - self.y_range[0]) / self.spacing), 0, len(self.ys) - 1))
        ii, jj = np.nonzero(self.reached)
        k = int(np.argmin((ii - i) ** 2 + (jj - j) ** 2))
        return self.postures[ii[k], jj[k]].copy()

    def bounds(self) -> tuple[float, float, float, float]:
        """x_min, x_max, y_min, y_max of the reachable workspace."""
        return (float(self.cells[:, 0].min()), float(self.cells[:, 0].max() + self.spacing),
                float(self.cells[:, 1].min()), float(self.cells[:, 1].max() + self.spacing))
