"""The humanoid as the URDF describes it: joints, their limits, and where its frames are for given joints.

One model for every part of the cell that needs the robot's geometry (the arm driver's kinematics, the
simulator's head camera and the arm that occludes it), read from ``config/hockey/humanoid.urdf`` with
pinocchio, so that no link length or limit is written twice. Acceleration limits are not part of URDF;
they come from the ros2_control ``joint_limits`` file beside it, and a joint the URDF bounds but the file
does not is an error rather than an unlimited joint.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pinocchio as pin
import yaml

__all__ = ['ARM_JOINTS', 'HEAD_JOINTS', 'Humanoid', 'JointLimits', 'ModelError', 'Shape']

ARM_JOINTS: tuple[str, ...] = ('r_shoulder_pitch', 'r_shoulder_roll', 'r_shoulder_yaw', 'r_elbow',
                               'r_wrist_yaw', 'r_wrist_pitch', 'r_wrist_roll')
"""The playing arm's joints, shoulder to wrist: the order of every joint vector of the arm."""
HEAD_JOINTS: tuple[str, ...] = ('head_pan', 'head_tilt')


class ModelError(ValueError):
    """The URDF or the limits file does not describe the humanoid the cell expects."""


@dataclass(frozen=True, slots=True, kw_only=True)
class JointLimits:
    """Limits of some joints, in the order of ``names`` (rad, rad/s, rad/s^2)."""

    names: tuple[str, ...]
    lower: np.ndarray
    upper: np.ndarray
    velocity: np.ndarray
    acceleration: np.ndarray

    def shrunk(self, fraction: float) -> JointLimits:
        """The position range narrowed about its middle to ``fraction`` of its width (0.95: the challenge's 95 %)."""
        middle = (self.lower + self.upper) / 2
        half = (self.upper - self.lower) / 2 * fraction
        return JointLimits(names=self.names, lower=middle - half, upper=middle + half, velocity=self.velocity,
                           acceleration=self.acceleration)


@dataclass(frozen=True, slots=True, kw_only=True)
class Shape:
    """One of a link's visual shapes placed in ``table``: a cylinder along its z axis or a box about its centre."""

    link: str
    kind: str
    """``cylinder`` or ``box`` (the only shapes the humanoid's URDF uses)."""
    rotation: np.ndarray
    translation: np.ndarray
    half_extents: np.ndarray
    """Half the box's sides, or (radius, radius, half length) for a cylinder."""


def _acceleration_limits(path: Path) -> dict[str, float]:
    try:
        document = yaml.safe_load(path.read_text())
    except (OSError, yaml.YAMLError) as error:
        raise ModelError(f'{path}: cannot read the joint limits: {error}') from None
    entries = document.get('joint_limits') if isinstance(document, Mapping) else None
    if not isinstance(entries, Mapping):
        raise ModelError(f"{path}: expected a mapping 'joint_limits' of joint name to limits")
    limits = {}
    for name, entry in entries.items():
        if not (isinstance(entry, Mapping) and entry.get('has_acceleration_limits') is True):
            raise ModelError(f'{path}: joint {name!r} has no acceleration limit '
                             '(has_acceleration_limits: true, max_acceleration)')
        value = entry.get('max_acceleration')
        if not isinstance(value, int | float) or isinstance(value, bool) or not value > 0:
            raise ModelError(f'{path}: joint {name!r}: max_acceleration must be a positive number, not {value!r}')
        limits[str(name)] = float(value)
    return limits


class Humanoid:
    """The humanoid's kinematic model (pinocchio) with the limits of each of its joints."""

    def __init__(self, urdf: str | Path, *, joint_limits: str | Path | None = None) -> None:
        urdf = Path(urdf)
        try:
            self.model = pin.buildModelFromUrdf(str(urdf))
        except (RuntimeError, ValueError) as error:
            raise ModelError(f'{urdf}: not a URDF pinocchio can read: {error}') from None
        self._data = self.model.createData()
        names = [self.model.names[i] for i in range(1, self.model.njoints)]
        missing = [name for name in (*ARM_JOINTS, *HEAD_JOINTS) if name not in names]
        if missing:
            raise ModelError(f'{urdf}: no joint named {", ".join(missing)}')
        self.joint_names: tuple[str, ...] = tuple(names)
        """Every moving joint, in the model's configuration order."""
        limits_path = Path(joint_limits) if joint_limits is not None else urdf.with_name('joint_limits.yaml')
        acceleration = _acceleration_limits(limits_path)
        unbounded = [name for name in self.joint_names if name not in acceleration]
        if unbounded:
            raise ModelError(f'{limits_path}: no acceleration limit for {", ".join(unbounded)}')
        self._acceleration = np.array([acceleration[name] for name in self.joint_names])
        self._visual = pin.buildGeomFromUrdf(self.model, str(urdf), pin.GeometryType.VISUAL)
        self._visual_data = pin.GeometryData(self._visual)
        self._visual_cache: dict[tuple[str, ...], list[int]] = {}

    def index(self, joints: Sequence[str]) -> np.ndarray:
        """Positions of ``joints`` in the model's configuration vector."""
        try:
            return np.array([self.joint_names.index(name) for name in joints], dtype=int)
        except ValueError:
            unknown = [name for name in joints if name not in self.joint_names]
            raise ModelError(f'the humanoid has no joint named {", ".join(unknown)}') from None

    def limits(self, joints: Sequence[str] = ARM_JOINTS) -> JointLimits:
        at = self.index(joints)
        return JointLimits(names=tuple(joints), lower=self.model.lowerPositionLimit[at].copy(),
                           upper=self.model.upperPositionLimit[at].copy(), velocity=self.model.velocityLimit[at].copy(),
                           acceleration=self._acceleration[at].copy())

    def configuration(self, values: Mapping[str, float]) -> np.ndarray:
        """The full configuration vector from named joint values; joints not named are at zero."""
        q = np.zeros(self.model.nq)
        if values:
            q[self.index(list(values))] = list(values.values())
        return q

    def frame_id(self, frame: str) -> int:
        if not self.model.existFrame(frame):
            raise ModelError(f'the humanoid has no frame named {frame!r}')
        return int(self.model.getFrameId(frame))

    def frame_poses(self, q: np.ndarray, frames: Sequence[str]) -> dict[str, tuple[np.ndarray, np.ndarray]]:
        """Rotation and translation of each frame in ``table`` (the URDF's root) for configuration ``q``."""
        pin.framesForwardKinematics(self.model, self._data, q)
        return self._frame_poses(frames)

    def _frame_poses(self, frames: Sequence[str]) -> dict[str, tuple[np.ndarray, np.ndarray]]:
        poses = {}
        for frame in frames:
            placement = self._data.oMf[self.frame_id(frame)]
            poses[frame] = (placement.rotation.copy(), placement.translation.copy())
        return poses

    def visuals(self, q: np.ndarray, links: Sequence[str]) -> list[Shape]:
        """The visual shapes of ``links`` for configuration ``q`` (what a camera sees of the robot)."""
        shapes = []
        for i, (rotation, translation) in zip(self._visual_indices(links), self.visual_placements(q, links)[0], strict=True):
            item = self._visual.geometryObjects[i]
            link, geometry = self.model.frames[item.parentFrame].name, item.geometry
            if hasattr(geometry, 'halfSide'):
                kind, half = 'box', np.array(geometry.halfSide, dtype=float)
            elif hasattr(geometry, 'halfLength'):
                radius = float(geometry.radius)
                kind, half = 'cylinder', np.array([radius, radius, float(geometry.halfLength)])
            else:
                raise ModelError(f'link {link!r}: only boxes and cylinders are drawn, not {type(geometry).__name__}')
            shapes.append(Shape(link=link, kind=kind, rotation=rotation, translation=translation, half_extents=half))
        return shapes

    def visual_placements(self, q: np.ndarray, links: Sequence[str], frames: Sequence[str] = ()
                          ) -> tuple[list[tuple[np.ndarray, np.ndarray]], dict[str, tuple[np.ndarray, np.ndarray]]]:
        """Rotation and translation in ``table`` of each of :meth:`visuals`' shapes, in its order, and :meth:`frame_poses`.

        A renderer learns the shapes once and asks only where they are each frame (building the
        shapes anew is most of the cost), and where its camera's frame is, from the same kinematics.
        """
        pin.framesForwardKinematics(self.model, self._data, q)
        pin.updateGeometryPlacements(self.model, self._data, self._visual, self._visual_data)
        placements = self._visual_data.oMg
        shapes = [(placements[i].rotation.copy(), placements[i].translation.copy()) for i in self._visual_indices(links)]
        return shapes, self._frame_poses(frames)

    def _visual_indices(self, links: Sequence[str]) -> list[int]:
        key = tuple(links)
        indices = self._visual_cache.get(key)
        if indices is None:
            indices = self._visual_cache[key] = [
                i for i, item in enumerate(self._visual.geometryObjects) if self.model.frames[item.parentFrame].name in key]
        return indices
