"""The hockey agent in one process: shots taken in the simulated cell, and the harness playing a short seeded game."""

from __future__ import annotations

import statistics
from pathlib import Path

import pytest

from lfo_msgs_py.values import PrimitiveInstance
from lfo_primitives_ros.framework.database import PrimitiveDatabase
from lfo_primitives_ros.hockey.controllers import ControllerParams, HockeyController
from lfo_primitives_ros.hockey.models import ExactModels
from lfo_primitives_ros.hockey.table import load_table
from lfo_sim_bridge.hockey.experiment import drills, driver_reach, main, shot_drill

CONFIG = Path(__file__).resolve().parents[3] / 'config' / 'hockey'
TABLE = load_table(CONFIG / 'table.yaml')
URDF = CONFIG / 'humanoid.urdf'


def take(plant: str, count: int, kind: str) -> list:
    shots = []
    for drill in [d for d in drills(count, seed=5) if d.kind == kind]:
        controller = HockeyController(kind, TABLE, ExactModels(TABLE), driver_reach(URDF), ControllerParams())
        shots.append(shot_drill(drill, controller, table=TABLE, urdf=URDF, plant=plant))
    return shots


def test_straight_shots_at_pucks_at_rest_cross_the_goal_line_near_their_targets() -> None:
    """Exact models, the table's noise, the driver's shaping on the kinematic plant: a few centimetres off."""
    shots = take('kinematic', 3, 'straight_shot')
    assert all(shot is not None and shot.error_m is not None for shot in shots), shots
    errors = [abs(shot.error_m) for shot in shots]
    assert statistics.fmean(errors) < 0.06 and max(errors) < 0.08, shots
    assert sum(shot.on_target for shot in shots) >= 2, shots


def test_a_straight_shot_through_the_real_arm_driver_goes_where_it_was_aimed() -> None:
    """The same shot with the humanoid's arm through the real driver (IK, servos, the arm's mass)."""
    (shot,) = take('arm', 1, 'straight_shot')
    assert shot is not None and shot.error_m is not None, shot
    assert abs(shot.error_m) < 0.1, shot


@pytest.fixture
def database(tmp_path: Path) -> Path:
    """A few primitives of every kind the agent needs to play from (robot's side): enough to decide in any state."""
    path = tmp_path / 'observed.db'
    points = [
        ('straight_shot', (-0.66, -0.05, 0.0, 0.0, -0.8, -0.05), {'target_y': 0.02, 'speed': 1.6}),
        ('bank_shot', (-0.66, -0.2, 0.0, 0.0, -0.8, -0.2), {'target_y': 0.0, 'rim_x': 0.0, 'rim_y': -0.487, 'speed': 1.6}),
        ('straight_shot', (-0.3, 0.0, -1.0, 0.0, -0.8, 0.0), {'target_y': -0.03, 'speed': 1.5}),
        ('defend_goal', (0.0, 0.1, -2.5, -0.2, -0.84, 0.0), {'x': -0.84, 'y': 0.02}),
        ('defend_goal', (-0.4, -0.2, -2.0, 0.3, -0.84, 0.0), {'x': -0.84, 'y': -0.05}),
        ('idle', (0.5, 0.0, 1.0, 0.0, -0.84, 0.0), {'x': -0.84, 'y': 0.0}),
        ('idle', (0.6, 0.2, 0.0, 0.0, -0.8, 0.0), {'x': -0.84, 'y': 0.0}),
    ]
    with PrimitiveDatabase(path, create=True, task='hockey') as db:
        for i, (kind, state, goal) in enumerate(points):
            db.add(PrimitiveInstance(kind=kind, start_state=state, sub_goal=goal, source='test', game=1,
                                     start_ns=i * 10**9, end_ns=i * 10**9 + 5 * 10**8))
    return path


def test_the_harness_plays_a_short_seeded_game_of_the_agent_and_the_baseline(database: Path,
                                                                              capsys: pytest.CaptureFixture[str]) -> None:
    args = ['--database', str(database), '--games', '1', '--game-s', '5', '--models', 'exact', '--drills', '0',
            '--jobs', '1', '--agent', str(CONFIG / 'agent.yaml'), '--table', str(CONFIG / 'table.yaml'),
            '--urdf', str(URDF)]
    assert main(args) == 0
    out = capsys.readouterr().out
    assert 'agent (exact models) against the person (5 s games)' in out and 'baseline against the person' in out
    assert out.count('total') == 2 and 'goal difference over the same 1 games: agent (exact models)' in out
    assert 'shot accuracy, in the games' in out and 'x real time' in out


def test_the_harness_refuses_a_database_it_cannot_use(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    (tmp_path / 'not.db').write_text('no database')
    assert main(['--database', str(tmp_path / 'not.db'), '--agent', str(CONFIG / 'agent.yaml')]) == 2
    assert 'not.db' in capsys.readouterr().err
