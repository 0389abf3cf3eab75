"""``hockey_practice``: Fig. 5's shots, both lines, learning from the robot's own shots into a copy of the database."""

from __future__ import annotations

import contextlib
import csv
import io
import math
from pathlib import Path

import numpy as np
import pytest

from lfo_msgs_py.values import PrimitiveInstance
from lfo_primitives_ros.framework.database import Environment, ModelSample, PrimitiveDatabase
from lfo_primitives_ros.hockey.models import ExactModels
from lfo_primitives_ros.hockey.table import load_table
from lfo_sim_bridge.hockey.practice_experiment import ShotRow, main, paired_difference, running_average

CONFIG = Path(__file__).resolve().parents[3] / 'config' / 'hockey'
TABLE = load_table(CONFIG / 'table.yaml')


def _samples(rng: np.random.Generator) -> list[ModelSample]:
    """What a person's play would teach: noisy outcomes of a hand that recoils more than the robot's paddle does."""
    hand = ExactModels(TABLE, recoil=0.2)
    out = []

    def add(model: str, inputs: tuple[float, ...], value: np.ndarray, sd: float) -> None:
        outputs = tuple(float(v) for v in value + rng.normal(0.0, sd, len(value)))
        out.append(ModelSample(model=model, inputs=inputs, outputs=outputs, source='test', game=1, stamp_ns=len(out)))

    for _ in range(300):
        vn, vt = rng.uniform(-2.0, 0.5), rng.uniform(-1.0, 1.0)
        inputs = (vn, vt, rng.uniform(0.0, 3.0), rng.uniform(-0.8, 0.8))
        add('paddle_impact', inputs, hand.impact(*inputs).value, 0.05)
        speed, angle = rng.uniform(0.3, 4.0), rng.uniform(0.05, 1.5)
        add('rim_impact', (speed, angle), hand.rim(speed, angle).value, 0.02)
        speed = rng.uniform(0.1, 4.0)
        add('free_motion', (speed,), hand.deceleration(speed).value, 0.01)
    return out


@pytest.fixture(scope='module')
def database(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """Shots to select from, and the person's model samples: the observed database the harness starts from."""
    path = tmp_path_factory.mktemp('observed') / 'observed.db'
    with PrimitiveDatabase(path, create=True, task='hockey', environment=Environment.of_file(CONFIG / 'table.yaml')) as db:
        for i, (kind, goal) in enumerate([('straight_shot', {'target_y': 0.0, 'speed': 1.6}),
                                          ('bank_shot', {'target_y': 0.0, 'rim_x': 0.0, 'rim_y': 0.487, 'speed': 1.6}),
                                          ('idle', {'x': -0.84, 'y': 0.0})]):
            db.add(PrimitiveInstance(kind=kind, start_state=(-0.66, 0.0, 0.0, 0.0, -0.8, 0.0), sub_goal=goal, source='test',
                                     game=1, start_ns=i * 10**9, end_ns=i * 10**9 + 5 * 10**8))
        db.add_samples(_samples(np.random.default_rng(3)))
    return path


def _run(database: Path, out: Path, *extra: str) -> int:
    return main(['--database', str(database), '--out', str(out), '--kinds', 'straight_shot', '--shots', '5',
                 '--observed', '2', '--practice', '2', '--games', '0', '--jobs', '1', '--agent', str(CONFIG / 'agent.yaml'),
                 '--table', str(CONFIG / 'table.yaml'), '--urdf', str(CONFIG / 'humanoid.urdf'), *extra])


@pytest.fixture(scope='module')
def run(database: Path, tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, str]:
    out = tmp_path_factory.mktemp('practice')
    printed = io.StringIO()
    with contextlib.redirect_stdout(printed), contextlib.redirect_stderr(io.StringIO()):
        assert _run(database, out) == 0
    return out, printed.getvalue()


def test_both_lines_shoot_the_same_targets_and_every_shot_is_in_the_csv(run: tuple[Path, str]) -> None:
    out, _ = run
    with (out / 'shots.csv').open() as file:
        rows = list(csv.DictReader(file))
    assert len(rows) == 10 and {r['line'] for r in rows} == {'learned', 'exact'}
    phases = {int(r['shot']): r['phase'] for r in rows if r['line'] == 'learned'}
    assert phases == {1: 'observed', 2: 'observed', 3: 'practice', 4: 'practice', 5: 'practised'}
    by_line = {line: {int(r['shot']): (r['target_y'], r['seed'], r['puck_x']) for r in rows if r['line'] == line}
               for line in ('learned', 'exact')}
    assert by_line['learned'] == by_line['exact']
    assert sum(r['crossed_y'] != '' for r in rows) >= 8, rows  # shots that reach the goal line are measured
    assert (out / 'fig5.png').stat().st_size > 10_000


def test_practice_adds_the_robots_own_shots_marked_practice_and_keeps_what_was_observed(database: Path,
                                                                                       run: tuple[Path, str]) -> None:
    out, printed = run
    with PrimitiveDatabase(database, task='hockey') as observed:
        before = observed.sample_counts()
    with PrimitiveDatabase(out / 'practice-straight_shot.db', task='hockey') as practised:
        assert practised.sample_counts(origin='observed') == before
        learned = practised.sample_counts(origin='practice')
    assert learned.get('paddle_impact', 0) >= 2, learned  # each of the two practice shots is one paddle impact at least
    with (out / 'shots.csv').open() as file:
        added = [int(r['samples']) for r in csv.DictReader(file) if r['phase'] == 'practice']
    assert sum(added) == sum(learned.values())
    assert 'straight_shot' in printed and 'practised' in printed and 'what the practised models know' in printed


def test_a_database_it_cannot_use_is_named_with_exit_code_2(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    (tmp_path / 'not.db').write_text('no database')
    assert _run(tmp_path / 'not.db', tmp_path / 'out') == 2
    assert 'not.db' in capsys.readouterr().err
    PrimitiveDatabase(tmp_path / 'unrecorded.db', create=True, task='hockey').close()
    assert _run(tmp_path / 'unrecorded.db', tmp_path / 'out') == 2
    assert 'records no layout or table it was built for' in capsys.readouterr().err


def test_the_running_average_is_of_the_last_five_shots_that_crossed() -> None:
    def row(shot: int, error: float | None) -> ShotRow:
        return ShotRow(kind='straight_shot', shot=shot, line='learned', phase='observed', seed=0, puck_x=0.0, puck_y=0.0,
                       target_y=0.0, crossed_y=error, error_m=error, outcome='goal', speed=1.0, simulated_s=1.0, samples=0)

    errors = [0.1, None, -0.3, 0.2, 0.1, 0.1, 0.5]
    average = running_average([row(i + 1, e) for i, e in enumerate(errors)])
    assert average[0] == pytest.approx(0.1) and average[1] == pytest.approx(0.1)
    assert average[4] == pytest.approx((0.1 + 0.3 + 0.2 + 0.1) / 4)
    assert average[6] == pytest.approx((0.3 + 0.2 + 0.1 + 0.1 + 0.5) / 5)
    assert math.isnan(running_average([row(1, None)])[0])


def test_the_difference_from_the_floor_is_paired_shot_by_shot_over_the_shots_both_lines_measured() -> None:
    def row(shot: int, line: str, error: float | None) -> ShotRow:
        return ShotRow(kind='straight_shot', shot=shot, line=line, phase='observed', seed=0, puck_x=0.0, puck_y=0.0,
                       target_y=0.0, crossed_y=error, error_m=error, outcome='goal', speed=1.0, simulated_s=1.0, samples=0)

    exact = [row(i, 'exact', e) for i, e in enumerate([0.01, -0.02, 0.03, 0.01, None])]
    worse = [row(i, 'learned', e) for i, e in enumerate([0.05, 0.06, -0.07, 0.04, 0.5])]  # the last: no exact pair
    low, high = paired_difference(worse, exact)
    assert 0.0 < low < 0.0375 < high  # the mean of 0.04, 0.04, 0.04, 0.03, its interval above zero
    same = [row(i, 'learned', e) for i, e in enumerate([0.02, -0.01, 0.03, 0.0, None])]
    low, high = paired_difference(same, exact)
    assert low < 0.0 < high
    assert all(math.isnan(v) for v in paired_difference(worse[:1], exact))
