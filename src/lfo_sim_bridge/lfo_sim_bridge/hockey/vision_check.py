"""Head-camera scenes and the tracker measured on them against the scene's ground truth.

Two kinds of scene. Scripted ones (:func:`scripted_frames`), whose truth is exact and whose
extremes are chosen: a puck bouncing off the rims at up to about 4 m/s, the robot's paddle where its
arm holds it (the arm sweeping over the puck), the person's paddle moving on its half, and the head
panning and tilting all the while. Played ones (:func:`played_frames`): the physics with the
scripted person shooting at the robot's idle arm (at its rest posture), the head following the puck
as fast as its joints allow; there the puck meets rims and mallets as it does in a game, goes into
goals and under the arm. The tests and ``benchmarks/hockey_vision.py`` share this, so the figures
the benchmark prints are the ones the tests hold to.
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from lfo_primitives_ros.hockey.humanoid import ARM_JOINTS, HEAD_JOINTS, Humanoid
from lfo_primitives_ros.hockey.kinematics import ArmKinematics
from lfo_primitives_ros.hockey.table import Table, load_table
from lfo_sim_bridge.camera import Pinhole
from lfo_sim_bridge.hockey.person import ScriptedPerson
from lfo_sim_bridge.hockey.physics import HockeyPhysics, PaddleState, PuckState
from lfo_sim_bridge.hockey.render import HeadCamera, HeadCameraParams
from lfo_vision.camera_info import load_calibration
from lfo_vision.config import load_tracker_params
from lfo_vision.lens import Lens
from lfo_vision.tracker import BlobTracker, TrackerParams

__all__ = ['Accuracy', 'Cell', 'Frame', 'load_cell', 'measure', 'played_frames', 'scripted_frames']

FRAME_S = 1.0 / 60


@dataclass(frozen=True)
class Cell:
    table: Table
    humanoid: Humanoid
    camera: Pinhole
    tracker: TrackerParams
    urdf: Path

    def head_camera(self, params: HeadCameraParams | None = None, seed: int = 0) -> HeadCamera:
        """The simulated head camera, drawing the markers where and as large as the vision configuration says."""
        params = params or HeadCameraParams()
        if self.tracker.marker_radius_m > 0:
            params = dataclasses.replace(params, marker_radius=self.tracker.marker_radius_m)
        return HeadCamera(self.table, self.humanoid, self.camera, markers=self.tracker.markers, params=params, seed=seed)

    def blob_tracker(self, **changes: object) -> BlobTracker:
        return BlobTracker(dataclasses.replace(self.tracker, **changes), Lens(self.camera.matrix))


def load_cell(config: Path) -> Cell:
    """The cell as ``config/hockey`` describes it: table, humanoid, head camera intrinsics, vision."""
    return Cell(table=load_table(config / 'table.yaml'), humanoid=Humanoid(config / 'humanoid.urdf'),
                camera=Pinhole.from_calibration(load_calibration(config / 'camera.yaml')),
                tracker=load_tracker_params(config / 'vision.yaml'), urdf=config / 'humanoid.urdf')


@dataclass(frozen=True)
class Frame:
    time_s: float
    q: np.ndarray
    puck: PuckState
    robot_paddle: PaddleState
    person_paddle: PaddleState


def _bounce(position: float, velocity: float, limit: float) -> tuple[float, float]:
    if position > limit:
        return 2 * limit - position, -abs(velocity)
    if position < -limit:
        return -2 * limit - position, abs(velocity)
    return position, velocity


def scripted_frames(cell: Cell, frames: int, *, seed: int = 0, head: bool = True,
                    arm_over_puck: bool = True) -> Iterator[Frame]:
    """A scene at 60 Hz: the puck bouncing off the rims (speed 1 to 4 m/s), the arm sweeping, the head moving."""
    rng = np.random.default_rng(seed)
    t, h = cell.table, cell.humanoid
    x_limit, y_limit = t.length / 2 - t.puck_radius, t.width / 2 - t.puck_radius
    x, y = rng.uniform(-0.5, 0.5), rng.uniform(-0.3, 0.3)
    heading = rng.uniform(0, 2 * math.pi)
    last_paddle: np.ndarray | None = None
    for i in range(frames):
        time_s = i * FRAME_S
        speed = 2.5 + 1.5 * math.sin(2 * math.pi * time_s / 3.0)
        vx, vy = speed * math.cos(heading), speed * math.sin(heading)
        pan = 0.3 * math.sin(2 * math.pi * time_s / 2.7) if head else 0.0
        tilt = 0.9 + 0.12 * math.sin(2 * math.pi * time_s / 1.9) if head else 0.9
        sweep = math.sin(2 * math.pi * time_s / 2.2) if arm_over_puck else 0.0
        q = h.configuration({'head_pan': pan, 'head_tilt': tilt, 'r_shoulder_pitch': -0.9 + 0.25 * sweep,
                             'r_shoulder_roll': 0.35 * sweep, 'r_elbow': -0.8})
        paddle = h.frame_poses(q, ['paddle'])['paddle'][1]
        paddle_v = np.zeros(3) if last_paddle is None else (paddle - last_paddle) / FRAME_S
        last_paddle = paddle
        person_x, person_y = 0.65 + 0.15 * math.sin(time_s * 2.1), 0.3 * math.sin(time_s * 1.3)
        person_vx, person_vy = 0.15 * 2.1 * math.cos(time_s * 2.1), 0.3 * 1.3 * math.cos(time_s * 1.3)
        yield Frame(time_s, q, PuckState(x, y, vx, vy, 0.0),
                    PaddleState(float(paddle[0]), float(paddle[1]), float(paddle[2]), float(paddle_v[0]), float(paddle_v[1])),
                    PaddleState(person_x, person_y, 0.0, person_vx, person_vy))
        x, vx = _bounce(x + vx * FRAME_S, vx, x_limit)
        y, vy = _bounce(y + vy * FRAME_S, vy, y_limit)
        heading = math.atan2(vy, vx)


PAN_RANGE = (-0.6, 0.6)
TILT_RANGE = (0.5, 1.2)
"""The head's range in play (rad): at least four markers stay in view over it (the benchmark prints the margins)."""


def played_frames(cell: Cell, seconds: float, *, seed: int = 0) -> Iterator[Frame]:
    """Frames at 60 Hz of the scripted person playing the robot's idle arm, the head following the puck.

    The physics runs in 1 ms steps, the person acting on each; the arm holds its rest posture (so
    the person plays a still goalkeeper, and the puck ends up under the arm), and a puck that dies
    on the robot's half or leaves the table is put back on the person's, as nobody returns it. The
    head aims at the puck's bearing and depression from the camera, inside the play range, as fast
    as its velocity limit lets it. Only frames with the puck on the table are given.
    """
    t, h = cell.table, cell.humanoid
    physics = HockeyPhysics(t, urdf=cell.urdf, seed=seed)
    person = ScriptedPerson(t, seed=seed)
    rng = np.random.default_rng(seed)
    rest = h.configuration(dict(zip(ARM_JOINTS, ArmKinematics(h).rest.tolist(), strict=True)))
    head = h.index(HEAD_JOINTS)
    step_rad = h.limits(HEAD_JOINTS).velocity * FRAME_S
    _, eye = cell.head_camera().camera_pose(rest)
    low, high = np.array([PAN_RANGE[0], TILT_RANGE[0]]), np.array([PAN_RANGE[1], TILT_RANGE[1]])
    gaze = np.array([0.0, 0.9])
    target = rest.copy()
    target[head] = gaze
    physics.set_joint_positions(target)
    physics.place_puck(0.4, 0.1)
    elapsed_ms = 0
    for i in range(round(seconds / FRAME_S)):
        puck = physics.puck()
        dx, dy = puck.x - eye[0], puck.y - eye[1]
        aim = np.clip([math.atan2(dy, dx), math.atan2(eye[2], math.hypot(dx, dy))], low, high)
        gaze = gaze + np.clip(aim - gaze, -step_rad, step_rad)
        target[head] = gaze
        physics.set_joint_targets(target, np.zeros(len(target)))
        while elapsed_ms < round((i + 1) * FRAME_S * 1000):
            hand = person.act(physics.time_s, physics.puck(), physics.person_paddle())
            physics.set_person_paddle_target(hand.x, hand.y, hand.vx, hand.vy)
            physics.step(0.001)
            elapsed_ms += 1
        puck = physics.puck()
        if abs(puck.x) > t.length / 2 or abs(puck.y) > t.width / 2 or (puck.x < 0.0 and math.hypot(puck.vx, puck.vy) < 0.02):
            physics.place_puck(0.4, float(rng.uniform(-0.3, 0.3)))
            continue
        q, _ = physics.joint_state()
        yield Frame(physics.time_s, q.copy(), puck, physics.robot_paddle(), physics.person_paddle())


@dataclass
class Accuracy:
    """The tracker's puck estimates against the truth, per half of the table."""

    errors: dict[str, list[float]] = field(default_factory=lambda: {'robot': [], 'far': []})
    missing: dict[str, int] = field(default_factory=lambda: {'robot': 0, 'far': 0})
    """Frames with the puck in view and no estimate of it (hidden by the arm, partly hidden, not found)."""
    out_of_view: int = 0
    """Frames with the puck outside the image (nothing to estimate from): not counted in either half."""
    uncalibrated: int = 0
    render_s: list[float] = field(default_factory=list)
    track_s: list[float] = field(default_factory=list)

    def rms(self, half: str) -> float:
        values = self.errors[half]
        return math.sqrt(sum(e * e for e in values) / len(values)) if values else math.nan


def measure(cell: Cell, frames: list[Frame], *, camera: HeadCamera | None = None, tracker: BlobTracker | None = None,
            settle: int = 10) -> Accuracy:
    """Renders each frame, tracks it, and compares the puck's estimate with the truth (after ``settle`` frames)."""
    camera = camera or cell.head_camera()
    tracker = tracker or cell.blob_tracker()
    result = Accuracy()
    for i, frame in enumerate(frames):
        started = time.perf_counter()
        image = camera.render(frame.q, frame.puck, frame.robot_paddle, frame.person_paddle, frame.time_s)
        result.render_s.append(time.perf_counter() - started)
        tracked = tracker.process(image, round((frame.time_s + 1.0) * 1e9))
        result.track_s.append(tracked.seconds)
        if i < settle:
            continue
        (u, v), = camera.project(frame.q, np.array([frame.puck.x, frame.puck.y, cell.table.puck_height]))[0]
        if not (0 <= u < cell.camera.width and 0 <= v < cell.camera.height_px):
            result.out_of_view += 1
            continue
        half = 'robot' if frame.puck.x < 0 else 'far'
        result.uncalibrated += not tracked.calibrated
        puck = next((s for s in tracked.states if s.object_name == 'puck'), None)
        if puck is None:
            result.missing[half] += 1
        else:
            result.errors[half].append(math.hypot(puck.x - frame.puck.x, puck.y - frame.puck.y))
    return result
