"""Learning from the robot's own shots: one batch of practice samples per impact of its paddle, none from the person's."""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest

from lfo_msgs_py.config import resolve_config_path
from lfo_msgs_py.values import GameEvent, GameEventKind, ObjectState
from lfo_primitives_ros.framework.database import ModelSample, PrimitiveDatabase
from lfo_primitives_ros.hockey.models import ExactModels, describe_models
from lfo_primitives_ros.hockey.practice import FollowedModels, ShotLearning, ShotSamples
from lfo_primitives_ros.hockey.table import Table, load_table

FRAME_S = 1.0 / 60.0
STEP_S = 0.001

Paddle = Callable[[float], tuple[float, float, float, float]]
"""A scripted paddle: time (s) -> x, y, vx, vy (m, m/s)."""


def stroke(start: tuple[float, float], velocity: tuple[float, float], t0: float, t1: float) -> Paddle:
    """A paddle resting at ``start``, moving at ``velocity`` from ``t0`` to ``t1``, then resting again."""
    def at(t: float) -> tuple[float, float, float, float]:
        moved = min(max(t - t0, 0.0), t1 - t0)
        moving = t0 <= t < t1
        return (start[0] + velocity[0] * moved, start[1] + velocity[1] * moved,
                velocity[0] if moving else 0.0, velocity[1] if moving else 0.0)
    return at


@dataclass
class Scene:
    """What the cell saw (60 Hz, 1 mm noise), and the true impacts: (time, what the puck met, x, y)."""

    frames: list[tuple[int, tuple[float, float], tuple[float, ...], tuple[float, ...]]]
    impacts: list[tuple[float, str, float, float]]


def play(table: Table, puck: tuple[float, float, float, float], robot: Paddle, person: Paddle, duration_s: float,
         seed: int = 1) -> Scene:
    """A kinematic table: the puck slides with the table's decay, bounces off rims and paddles (restitution
    relative to a paddle that does not give); the paddles move as scripted."""
    rng = np.random.default_rng(seed)
    x, y, vx, vy = puck
    half_x, half_y = table.length / 2 - table.puck_radius, table.width / 2 - table.puck_radius
    contact = table.puck_radius + table.mallet_radius
    frames, impacts = [], []
    t, next_frame = 0.0, FRAME_S
    while t < duration_s:
        t += STEP_S
        decay = math.exp(-table.puck_decay_per_s * STEP_S)
        vx, vy = vx * decay, vy * decay
        x, y = x + vx * STEP_S, y + vy * STEP_S
        for name, paddle in (('robot_paddle', robot), ('person_paddle', person)):
            px, py, pvx, pvy = paddle(t)
            dx, dy = x - px, y - py
            distance = math.hypot(dx, dy)
            nx, ny = dx / distance, dy / distance
            closing = (vx - pvx) * nx + (vy - pvy) * ny
            if distance < contact and closing < 0.0:
                vx, vy = vx - (1 + table.mallet_restitution) * closing * nx, vy - (1 + table.mallet_restitution) * closing * ny
                x, y = px + nx * contact, py + ny * contact
                impacts.append((t, name, x, y))
        if abs(y) > half_y and vy * y > 0:
            vx, vy = vx * table.rim_tangential_retention, -vy * table.rim_restitution
            impacts.append((t, 'side_rim', x, y))
        if abs(x) > half_x and vx * x > 0:
            vx, vy = -vx * table.rim_restitution, vy * table.rim_tangential_retention
            impacts.append((t, 'end_rim', x, y))
        if t >= next_frame - 1e-9:
            next_frame += FRAME_S
            noise = rng.normal(0.0, 0.001, 2)
            frames.append((round(t * 1e9), (x + noise[0], y + noise[1]), robot(t), person(t)))
    return Scene(frames=frames, impacts=impacts)


def learn(table: Table, scene: Scene, events: list[GameEvent] = (), *, follow_games: bool = False,
          finish: bool = True) -> list[tuple[int, ShotSamples]]:
    """Feed the scene as the live graph does (paddle states, the puck, events at their time); each shot with the
    frame index at which it came out."""
    learning = ShotLearning(table, follow_games=follow_games)
    out: list[tuple[int, ShotSamples]] = []
    pending = sorted(events, key=lambda e: e.stamp_ns)
    for i, (stamp_ns, (x, y), robot, person) in enumerate(scene.frames):
        while pending and pending[0].stamp_ns <= stamp_ns:
            out += [(i, s) for s in learning.on_game_event(pending.pop(0))]
        out += [(i, s) for s in learning.on_robot_paddle(stamp_ns, *robot)]
        out += [(i, s) for s in learning.on_person_paddle(ObjectState(stamp_ns=stamp_ns, frame_id='table',
                                                                      object_name='person_paddle', x=person[0],
                                                                      y=person[1], vx=0.0, vy=0.0))]
        out += [(i, s) for s in learning.on_puck(ObjectState(stamp_ns=stamp_ns, frame_id='table', object_name='puck',
                                                             x=x, y=y, vx=0.0, vy=0.0))]
    if finish:
        out += [(len(scene.frames), s) for s in learning.finish()]
    return out


@pytest.fixture(scope='module')
def table() -> Table:
    return load_table(resolve_config_path('hockey/table.yaml'))


AWAY = stroke((0.85, -0.42), (0.0, 0.0), 0.0, 0.0)
"""The person's paddle out of the puck's way."""
STILL_ROBOT = stroke((-0.9, 0.35), (0.0, 0.0), 0.0, 0.0)


def bank_shot(table: Table) -> Scene:
    """The robot's paddle drives into a puck at rest towards the side rim on its left, 35 degrees off the table's
    axis; the puck goes off the rim to the person's end and back, off the other rim."""
    n = (math.cos(math.radians(35.0)), math.sin(math.radians(35.0)))
    back = table.puck_radius + table.mallet_radius + 0.1
    robot = stroke((-0.55 - back * n[0], -back * n[1]), (2.5 * n[0], 2.5 * n[1]), 0.2, 0.3)
    return play(table, (-0.55, 0.0, 0.0, 0.0), robot, AWAY, duration_s=1.3)


def test_a_robot_shot_gives_one_batch_of_practice_samples_its_impact_and_its_flight_to_the_persons_end(table: Table) -> None:
    scene = bank_shot(table)
    hit = next(i for i in scene.impacts if i[1] == 'robot_paddle')
    end = next(i for i in scene.impacts if i[1] == 'end_rim')
    rims = [i for i in scene.impacts if i[1] == 'side_rim']
    assert hit[0] < rims[0][0] < end[0] < rims[1][0]  # the scene is what it says: a rim either side of the end rim
    shots = [s for _, s in learn(table, scene)]
    assert len(shots) == 1
    shot = shots[0]
    assert shot.time_s == pytest.approx(hit[0], abs=FRAME_S)
    models = [s.model for s in shot.samples]
    assert models[0] == 'paddle_impact' and models.count('paddle_impact') == 1
    assert models.count('rim_impact') == 1 and models.count('free_motion') >= 1
    assert all(s.origin == 'practice' and s.source == 'practice' for s in shot.samples)
    # Nothing after the puck reached the person's end: the rim on the way back is not this shot's flight.
    assert all(hit[0] - FRAME_S <= s.stamp_ns / 1e9 <= end[0] + FRAME_S for s in shot.samples)
    rim = next(s for s in shot.samples if s.model == 'rim_impact')
    angle = rim.inputs[1]
    assert rim.outputs[0] / rim.inputs[0] == pytest.approx(math.hypot(table.rim_restitution * math.sin(angle),
                                                                      table.rim_tangential_retention * math.cos(angle)), abs=0.05)


def test_the_persons_shots_give_nothing(table: Table) -> None:
    person = stroke((0.75, 0.05), (-2.5, -0.6), 0.2, 0.32)
    scene = play(table, (0.5, 0.0, 0.0, 0.0), STILL_ROBOT, person, duration_s=2.0)
    assert any(i[1] == 'person_paddle' for i in scene.impacts) and any(i[1] == 'side_rim' for i in scene.impacts)
    assert learn(table, scene) == []
    # The recogniser did see the person's impact: it is ShotLearning that leaves it out.
    recognizer = ShotLearning(table, follow_games=False).recognizer
    for stamp_ns, (x, y), robot, paddle in scene.frames:
        recognizer.on_robot_paddle(stamp_ns, *robot)
        recognizer.on_person_paddle(ObjectState(stamp_ns=stamp_ns, frame_id='table', object_name='person_paddle',
                                                x=paddle[0], y=paddle[1], vx=0.0, vy=0.0))
        recognizer.on_puck(ObjectState(stamp_ns=stamp_ns, frame_id='table', object_name='puck', x=x, y=y, vx=0.0, vy=0.0))
    recognizer.finish()
    assert ('person_paddle', 'paddle_impact') in {(o, s.model) for o, s in recognizer.take_attributed_samples()}


def test_a_shot_the_person_returns_ends_at_their_paddle_and_comes_out_before_the_stream_ends(table: Table) -> None:
    robot = stroke((-0.75, 0.0), (2.2, 0.0), 0.2, 0.3)
    person = stroke((0.75, 0.03), (-0.6, 0.0), 0.4, 0.8)  # meets the puck and sends it back
    scene = play(table, (-0.55, 0.0, 0.0, 0.0), robot, person, duration_s=2.5)
    hits = [i for i in scene.impacts if i[1].endswith('paddle')]
    assert [h[1] for h in hits][:2] == ['robot_paddle', 'person_paddle'], scene.impacts
    out = learn(table, scene, finish=False)
    assert len(out) == sum(h[1] == 'robot_paddle' for h in hits)  # the puck comes back to the resting paddle too
    frame, shot = out[0]
    assert scene.frames[frame][0] / 1e9 < hits[1][0] + 1.0  # soon after the person's touch, not at the end
    assert all(s.stamp_ns / 1e9 <= hits[1][0] + FRAME_S for s in shot.samples)
    assert [s.model for s in shot.samples].count('paddle_impact') == 1


def test_in_a_game_a_goal_ends_the_flight_and_the_shot_carries_the_game(table: Table) -> None:
    scene = play(table, (-0.55, 0.0, 0.0, 0.0), stroke((-0.75, 0.0), (2.5, 0.0), 0.2, 0.3), AWAY, duration_s=1.5)
    arrival = next(i[0] for i in scene.impacts if i[1] == 'end_rim')  # the goal mouth: where the puck goes in
    events = [GameEvent(stamp_ns=0, game=4, kind=GameEventKind.STARTED, x=0.0, y=0.0, detail=''),
              GameEvent(stamp_ns=round(arrival * 1e9), game=4, kind=GameEventKind.GOAL, x=0.0, y=0.0, detail='robot')]
    out = learn(table, scene, events, follow_games=True, finish=False)
    assert len(out) == 1
    shot = out[0][1]
    assert {s.game for s in shot.samples} == {4}
    assert all(s.stamp_ns / 1e9 <= arrival + FRAME_S for s in shot.samples)


def _samples(table: Table, n: int, *, origin: str, recoil: float, seed: int) -> list[ModelSample]:
    """Samples of the three models from the exact ones (a paddle recoiling by ``recoil``), over the range shots use."""
    exact = ExactModels(table, recoil=recoil)
    rng = np.random.default_rng(seed)
    out = []
    for k in range(n):
        impact = (float(rng.uniform(-1.0, 0.5)), float(rng.uniform(-0.5, 0.5)), float(rng.uniform(0.3, 2.5)),
                  float(rng.uniform(-0.5, 0.5)))
        rim = (float(rng.uniform(0.5, 3.5)), float(rng.uniform(0.1, 1.4)))
        speed = (float(rng.uniform(0.2, 3.5)),)
        for model, inputs, outputs in (('paddle_impact', impact, exact.impact(*impact).value),
                                       ('rim_impact', rim, exact.rim(*rim).value),
                                       ('free_motion', speed, exact.deceleration(*speed).value)):
            out.append(ModelSample(model=model, inputs=inputs, outputs=tuple(float(v) for v in outputs), source='test',
                                   game=0, stamp_ns=k, origin=origin))
    return out


def test_the_followed_models_learn_the_robots_own_impacts_when_the_database_changes(table: Table, tmp_path: Path) -> None:
    path = tmp_path / 'practice.db'
    with PrimitiveDatabase(path, create=True, task='hockey') as db:
        db.add_samples(_samples(table, 150, origin='observed', recoil=0.0, seed=1))  # the person's hand does not give
        followed = FollowedModels(path, period_s=None)
        query = (-0.2, 0.0, 1.5, 0.0)
        before = followed.current.impact(*query).value[0]
        assert describe_models(followed.current) == {'models': f'learned at revision {db.revision}',
                                                     'paddle_impact': 'observed 150', 'rim_impact': 'observed 150',
                                                     'free_motion': 'observed 150'}
        assert not followed.refresh(db) and followed.relearnt == 0
        robot = ExactModels(table)  # the robot's arm recoils: its shots come off slower
        db.add_samples(_samples(table, 300, origin='practice', recoil=robot.recoil, seed=2))
        assert followed.refresh(db) and followed.relearnt == 1
        after = followed.current.impact(*query).value[0]
        truth = robot.impact(*query).value[0]
        assert abs(after - truth) < 0.5 * abs(before - truth)
        assert describe_models(followed.current)['paddle_impact'] == 'observed 150, practice 300'


def test_in_the_background_the_models_follow_the_database_while_the_old_ones_are_used(table: Table, tmp_path: Path) -> None:
    path = tmp_path / 'practice.db'
    with PrimitiveDatabase(path, create=True, task='hockey') as db:
        db.add_samples(_samples(table, 60, origin='observed', recoil=0.0, seed=1))
        followed = FollowedModels(path, period_s=0.05)
        first = followed.current
        db.add_samples(_samples(table, 20, origin='practice', recoil=0.0, seed=3))
        revision = db.revision
    try:
        for _ in range(600):  # until the thread has relearnt (a busy machine may take a while: no time is asserted)
            if followed.current.revision == revision:
                break
            time.sleep(0.05)
        assert followed.current.revision == revision and followed.current is not first and followed.problem == ''
        assert first.revision == revision - 1  # the models handed out before are whole, and stay as they were
    finally:
        followed.close()
