"""The hockey environment models: the exact ones against the simulator, the learned ones against the exact ones,
the puck's path, the impact inverted, aiming straight and off a rim."""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest

from lfo_primitives_ros.framework.database import ModelSample, PrimitiveDatabase
from lfo_primitives_ros.framework.models import Prediction
from lfo_primitives_ros.hockey.models import (
    ExactModels,
    LearnedModels,
    aim_shot,
    impact_sample,
    paddle_velocity_for,
    predict_path,
    rim_sample,
)
from lfo_primitives_ros.hockey.puck_model import PuckBelief
from lfo_primitives_ros.hockey.table import PhysicsNoise, load_table
from lfo_sim_bridge.hockey.physics import HockeyPhysics
from support.ros_graph import REPO_ROOT

TABLE = load_table(REPO_ROOT / 'config' / 'hockey' / 'table.yaml')
EXACT = ExactModels(TABLE)
HALF_WIDTH = TABLE.width / 2 - TABLE.puck_radius
QUIET = PhysicsNoise()


@dataclass
class Samples:
    inputs: np.ndarray
    outputs: np.ndarray

    def split(self, every: int = 4) -> tuple[Samples, Samples]:
        """Every ``every``-th sample held out, the rest to learn from."""
        held = np.arange(len(self.inputs)) % every == 0
        return Samples(self.inputs[~held], self.outputs[~held]), Samples(self.inputs[held], self.outputs[held])


def _impacts(count: int, seed: int) -> Samples:
    """Ground-truth impacts of the person's mallet, run at a moving puck from random directions and speeds.

    The paddle's velocity in a sample is the one the physics' impact model uses: the relative normal speed in
    is taken before the contact, the mallet's velocity added after it (the mallet recoils between), which is
    ``(e v_before + v_after) / (1 + e)`` along the normal; the tangential speed is kept whatever the mallet's.
    """
    physics = HockeyPhysics(TABLE, urdf=None, seed=seed)
    rng = np.random.default_rng(seed)
    reach, e = TABLE.puck_radius + TABLE.mallet_radius, TABLE.mallet_restitution
    inputs, outputs = [], []
    while len(inputs) < count:
        meet = np.array([rng.uniform(0.1, 0.5), rng.uniform(-0.2, 0.2)])
        puck_v = rng.uniform(-1.5, 1.5, 2)
        heading = rng.uniform(-math.pi, math.pi)
        mallet_v = rng.uniform(0.5, 3.0) * np.array([math.cos(heading), math.sin(heading)])
        turn = heading + rng.uniform(-0.7, 0.7)
        normal = np.array([math.cos(turn), math.sin(turn)])
        if (puck_v - mallet_v) @ normal > -0.3:  # not closing fast enough for a clean hit
            continue
        run_s = 0.1
        start = meet - reach * normal - mallet_v * run_s
        physics.place_puck(-0.8, 0.0)  # out of the way while the mallet goes to its start
        physics.set_person_paddle_target(*start)
        physics.step(0.15)
        physics.place_puck(*(meet - puck_v * run_s), *puck_v)
        physics.contacts_since_last()
        for k in range(1, 31):
            physics.set_person_paddle_target(*(start + mallet_v * k * 0.005), *mallet_v)
            physics.step(0.005)
        hits = [c for c in physics.contacts_since_last() if c.kind == 'person_paddle']
        if not hits:
            continue
        c = hits[0]
        paddle = (e * np.array(c.other_velocity) + np.array(c.other_velocity_out)) / (1 + e)
        x, y = impact_sample(puck_in=c.velocity_in, puck_out=c.velocity_out, paddle_velocity=tuple(paddle), normal=c.normal)
        inputs.append(x)
        outputs.append(y)
    return Samples(np.array(inputs), np.array(outputs))


def _rim_hits(count: int, seed: int) -> Samples:
    """Ground-truth side-rim impacts at random speeds and angles."""
    physics = HockeyPhysics(TABLE, urdf=None, seed=seed)
    rng = np.random.default_rng(seed)
    inputs, outputs = [], []
    while len(inputs) < count:
        side = rng.choice((-1, 1))
        speed, angle = rng.uniform(0.4, 4.0), rng.uniform(0.1, 1.5)
        physics.place_puck(rng.uniform(-0.5, 0.5), side * (HALF_WIDTH - 0.06), speed * math.cos(angle) * rng.choice((-1, 1)),
                           side * speed * math.sin(angle))
        physics.contacts_since_last()
        physics.step(round(0.08 + 0.06 / (speed * math.sin(angle)), 3))
        hits = [c for c in physics.contacts_since_last() if c.kind == 'rim']
        if hits:
            x, y = rim_sample(velocity_in=hits[0].velocity_in, velocity_out=hits[0].velocity_out, normal=hits[0].normal)
            inputs.append(x)
            outputs.append(y)
    return Samples(np.array(inputs), np.array(outputs))


def _free_motion(launches: int, seed: int) -> Samples:
    """The puck's speed and deceleration from its true velocity every 20 ms (central differences over 40 ms)."""
    physics = HockeyPhysics(TABLE, urdf=None, seed=seed)
    rng = np.random.default_rng(seed)
    inputs, outputs = [], []
    for _ in range(launches):
        speed = rng.uniform(0.2, 4.0)
        heading = rng.uniform(-0.2, 0.2)
        physics.place_puck(-0.85, rng.uniform(-0.2, 0.2), speed * math.cos(heading), speed * math.sin(heading))
        speeds = []
        for _ in range(int(min(1.5 / speed, 3.0) / 0.02)):
            physics.step(0.02)
            p = physics.puck()
            speeds.append(math.hypot(p.vx, p.vy))
        if len(physics.contacts_since_last()):
            continue
        for k in range(1, len(speeds) - 1):
            inputs.append((speeds[k],))
            outputs.append(((speeds[k - 1] - speeds[k + 1]) / 0.04,))
    return Samples(np.array(inputs), np.array(outputs))


@pytest.fixture(scope='module')
def samples() -> dict[str, Samples]:
    return {'paddle_impact': _impacts(240, seed=1), 'rim_impact': _rim_hits(160, seed=2), 'free_motion': _free_motion(30, seed=3)}


@pytest.fixture(scope='module')
def learned(samples: dict[str, Samples]) -> LearnedModels:
    return LearnedModels.from_data({name: s.split()[0] for name, s in samples.items()})


def _exact(name: str, query: np.ndarray) -> np.ndarray:
    model = {'paddle_impact': EXACT.impact, 'rim_impact': EXACT.rim, 'free_motion': EXACT.deceleration}[name]
    return model(*query).value


def _learned(models: LearnedModels, name: str, query: np.ndarray) -> Prediction:
    model = {'paddle_impact': models.impact, 'rim_impact': models.rim, 'free_motion': models.deceleration}[name]
    return model(*query)


# -- the exact models are the simulator's ------------------------------------------------------------------------


def test_the_exact_models_are_the_simulators_mean_outcome(samples: dict[str, Samples]) -> None:
    """Every ground-truth sample is the exact model's answer up to the noise of play (2 % restitution, 0.02 rad)."""
    for name, s in samples.items():
        errors = np.array([_exact(name, x) - y for x, y in zip(s.inputs, s.outputs, strict=True)])
        assert np.all(np.abs(errors.mean(axis=0)) < 0.02), (name, errors.mean(axis=0))
        assert np.all(np.sqrt(np.mean(errors**2, axis=0)) < 0.08), (name, np.sqrt(np.mean(errors**2, axis=0)))


def test_the_exact_path_is_where_the_simulated_puck_goes() -> None:
    physics = HockeyPhysics(TABLE, urdf=None, noise=QUIET)
    start = PuckBelief(-0.7, -0.1, 2.5, 1.6)
    physics.place_puck(start.x, start.y, start.vx, start.vy)
    path = predict_path(EXACT, start, table=TABLE, horizon_s=2.0)
    assert len(path.rim_hits) == 1 and path.rim_hits[0].side == 1
    for _ in range(40):
        physics.step(0.02)
        truth, predicted = physics.puck(), path.at(physics.time_s)
        assert predicted is not None
        # The soft contact keeps the puck at the rim for a few ms the path does not: millimetres.
        assert math.hypot(truth.x - predicted.x, truth.y - predicted.y) < 0.01
        assert math.hypot(truth.vx - predicted.vx, truth.vy - predicted.vy) < 0.02


# -- the learned models agree with the exact ones on held-out data ---------------------------------------------


@pytest.mark.parametrize('name', ['paddle_impact', 'rim_impact', 'free_motion'])
def test_learned_models_agree_with_the_exact_ones_within_the_noise(samples: dict[str, Samples], learned: LearnedModels,
                                                                   name: str) -> None:
    held = samples[name].split()[1]
    exact = np.array([_exact(name, x) for x in held.inputs])
    predictions = [_learned(learned, name, x) for x in held.inputs]
    learned_error = np.sqrt(np.mean((np.array([p.value for p in predictions]) - exact) ** 2, axis=0))
    noise = np.sqrt(np.mean((held.outputs - exact) ** 2, axis=0))
    print(f'{name}: learned - exact rms {learned_error}, noise rms {noise}, '
          f'far {sum(p.far for p in predictions)}/{len(predictions)}')
    assert np.all(learned_error < noise), (learned_error, noise)
    assert sum(p.far for p in predictions) <= len(predictions) // 10  # the data's range is supported


@pytest.mark.parametrize(('name', 'query'), [('paddle_impact', (-6.0, 0.0, 6.0, 0.0)), ('rim_impact', (9.0, 0.7)),
                                             ('free_motion', (8.0,))])
def test_queries_outside_the_datas_range_are_flagged_far(learned: LearnedModels, name: str, query: tuple[float, ...]) -> None:
    assert _learned(learned, name, np.array(query)).far


def test_every_model_is_needed_to_learn(samples: dict[str, Samples]) -> None:
    with pytest.raises(ValueError, match='rim_impact'):
        LearnedModels.from_data({'paddle_impact': samples['paddle_impact'], 'free_motion': samples['free_motion']})


def test_models_learned_from_the_database_are_those_of_its_samples(samples: dict[str, Samples], learned: LearnedModels,
                                                                   tmp_path: Path) -> None:
    database = PrimitiveDatabase(tmp_path / 'hockey.db', create=True, task='hockey')
    with pytest.raises(ValueError, match='no samples of the paddle_impact model'):
        LearnedModels.from_database(database)
    for name, s in samples.items():
        train = s.split()[0]
        database.add_samples(ModelSample(model=name, inputs=tuple(x), outputs=tuple(y), source='test', game=0, stamp_ns=k)
                             for k, (x, y) in enumerate(zip(train.inputs, train.outputs, strict=True)))
    from_file = LearnedModels.from_database(database)
    assert from_file.revision == database.revision
    query = samples['paddle_impact'].split()[1].inputs[0]
    assert from_file.impact(*query).value == pytest.approx(learned.impact(*query).value, abs=1e-12)


def test_a_learned_path_is_the_exact_one_within_centimetres(learned: LearnedModels) -> None:
    start = PuckBelief(-0.7, -0.1, 2.5, 1.6)
    exact = predict_path(EXACT, start, table=TABLE, horizon_s=2.0).crossing(TABLE.length / 2)
    guess = predict_path(learned, start, table=TABLE, horizon_s=2.0).crossing(TABLE.length / 2)
    assert exact is not None and guess is not None and not guess.far
    assert guess.y == pytest.approx(exact.y, abs=0.02) and guess.time_s == pytest.approx(exact.time_s, abs=0.01)


# -- the inverse ---------------------------------------------------------------------------------------------


@pytest.mark.parametrize('models', ['exact', 'learned'])
def test_the_paddle_velocity_found_sends_the_puck_where_it_was_wanted(learned: LearnedModels, models: str) -> None:
    model = EXACT if models == 'exact' else learned
    for puck_in, wanted in [((-1.0, 0.3), (2.5, 0.4)), ((0.0, 0.0), (1.5, -1.0)), ((-0.5, -0.8), (2.0, 1.2))]:
        solution = paddle_velocity_for(model, puck_velocity=puck_in, wanted_out=wanted)
        n = np.array(solution.normal)
        t = np.array([-n[1], n[0]])
        v, p = np.array(puck_in), np.array(solution.paddle_velocity)
        out = model.impact(v @ n, v @ t, p @ n, p @ t)
        table_out = out.value[0] * n + out.value[1] * t
        assert table_out == pytest.approx(wanted, abs=1e-3)  # forward(inverse(wanted)) == wanted, mm/s
        assert solution.error < 1e-3 and not solution.far
        exact = paddle_velocity_for(EXACT, puck_velocity=puck_in, wanted_out=wanted)
        assert solution.paddle_velocity == pytest.approx(exact.paddle_velocity, abs=0.1)


def test_a_tangential_speed_no_paddle_can_give_is_reported_not_forced() -> None:
    solution = paddle_velocity_for(EXACT, puck_velocity=(0.0, 0.0), wanted_out=(2.0, 1.0), normal=(1.0, 0.0))
    assert solution.error == pytest.approx(1.0, abs=1e-6)  # a frictionless push along x cannot give the puck vy
    assert solution.predicted_out == pytest.approx((2.0, 0.0), abs=1e-6)


# -- the path --------------------------------------------------------------------------------------------------


def test_a_path_bounces_off_the_side_rims_and_ends_at_the_end_line() -> None:
    path = predict_path(EXACT, PuckBelief(-0.5, 0.0, 1.0, 3.0), table=TABLE, horizon_s=5.0)
    assert [h.side for h in path.rim_hits][:3] == [1, -1, 1]
    assert path.end == 'end_line' and path.support == math.inf and not path.far
    for hit in path.rim_hits:
        assert abs(hit.y) == pytest.approx(HALF_WIDTH)
        assert hit.speed_out < hit.speed_in


def test_a_slow_puck_stops_and_rests() -> None:
    path = predict_path(EXACT, PuckBelief(0.0, 0.0, 0.05, 0.0), table=TABLE, horizon_s=30.0)
    assert path.end == 'stopped'
    rest = path.at(29.0)
    assert rest is not None and (rest.vx, rest.vy) == (0.0, 0.0)
    assert rest.x == pytest.approx(-(0.02 - 0.05) / TABLE.puck_decay_per_s, abs=1e-3)  # slid until 0.02 m/s


def test_a_puck_moving_away_never_crosses_the_line_behind_it() -> None:
    path = predict_path(EXACT, PuckBelief(0.0, 0.0, 1.0, 0.0), table=TABLE, horizon_s=2.0)
    assert path.crossing(-0.5) is None
    crossing = path.crossing(0.5)
    assert crossing is not None and crossing.y == pytest.approx(0.0)


def test_a_far_prediction_on_the_way_makes_the_crossing_far(learned: LearnedModels) -> None:
    fast = predict_path(learned, PuckBelief(-0.8, 0.0, 9.0, 0.0), table=TABLE, horizon_s=1.0).crossing(0.0)
    assert fast is not None and fast.far


# -- aiming ----------------------------------------------------------------------------------------------------


@pytest.mark.parametrize('rim', [0, 1, -1])
def test_an_aimed_shot_crosses_the_goal_line_at_the_target_in_the_simulator(rim: int) -> None:
    start, target = (-0.6, 0.15), (TABLE.length / 2, -0.05)
    aim = aim_shot(EXACT, table=TABLE, start=start, target=target, speed=3.0, rim=rim)
    assert aim.error < 1e-3 and aim.crossing is not None and len(aim.crossing.rim_hits) == abs(rim)
    physics = HockeyPhysics(TABLE, urdf=None, noise=QUIET)
    physics.set_person_paddle_target(TABLE.length / 2 - 0.1, -TABLE.width / 2 + 0.1)  # out of the shot's way
    physics.step(0.3)
    physics.place_puck(*start, *aim.velocity)
    while physics.puck().x < target[0] - 0.05 and physics.time_s < 2.0:  # the end rim is beside the goal: judge before it
        physics.step(0.001)
    path = predict_path(EXACT, PuckBelief(*start, *aim.velocity), table=TABLE, horizon_s=2.0)
    crossing = path.crossing(physics.puck().x)
    assert crossing is not None and physics.puck().y == pytest.approx(crossing.y, abs=0.01)
