"""The hockey agent in one process: the harness playing a short seeded game."""

from __future__ import annotations

from pathlib import Path

import pytest

from lfo_msgs_py.values import PrimitiveInstance
from lfo_primitives_ros.framework.database import Environment, PrimitiveDatabase
from lfo_primitives_ros.hockey.table import load_table
from lfo_sim_bridge.hockey.experiment import main

CONFIG = Path(__file__).resolve().parents[3] / 'config' / 'hockey'
TABLE = load_table(CONFIG / 'table.yaml')
URDF = CONFIG / 'humanoid.urdf'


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
    with PrimitiveDatabase(path, create=True, task='hockey', environment=Environment.of_file(CONFIG / 'table.yaml')) as db:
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
    PrimitiveDatabase(tmp_path / 'other.db', create=True, task='hockey',
                      environment=Environment(name='other_table.yaml', sha256='0' * 64)).close()
    assert main(['--database', str(tmp_path / 'other.db'), '--agent', str(CONFIG / 'agent.yaml')]) == 2
    assert "was built for 'other_table.yaml' (sha256 000000000000), not for 'table.yaml'" in capsys.readouterr().err
