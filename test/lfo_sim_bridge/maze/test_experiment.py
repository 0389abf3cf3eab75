"""maze_experiment: the agent's games in one process, a row each, a CSV of them, clear errors."""

from __future__ import annotations

import csv
from pathlib import Path

from lfo_sim_bridge.maze import experiment
from support.primitives import LAYOUT_FILE, write_observed


def test_games_are_played_reported_and_kept(tmp_path: Path, capsys) -> None:
    database = tmp_path / 'observed.db'
    write_observed(database)
    out = tmp_path / 'results' / 'agent.csv'
    assert experiment.main(['--database', str(database), '--games', '2', '--seed', '5', '--csv', str(out)]) == 0
    printed = capsys.readouterr().out
    rows = list(csv.DictReader(out.open()))
    assert [(row['game'], row['seed'], row['completed']) for row in rows] == [('1', '5', 'True'), ('2', '6', 'True')]
    assert all(10.0 < float(row['time_s']) < 40.0 for row in rows)
    assert 'total' in printed and 'x real time' in printed
    noisy = tmp_path / 'noisy.csv'
    assert experiment.main(['--database', str(database), '--games', '1', '--seed', '5', '--dynamics-noise', '0.3',
                            '--csv', str(noisy)]) == 0
    assert next(csv.DictReader(noisy.open()))['time_s'] != rows[0]['time_s']  # the noise reaches the marble


def test_a_missing_database_or_bad_agent_file_is_named(tmp_path: Path, capsys) -> None:
    assert experiment.main(['--database', str(tmp_path / 'none.db')]) == 2
    assert 'no primitive database at' in capsys.readouterr().err
    database = tmp_path / 'observed.db'
    write_observed(database)
    bad = tmp_path / 'agent.yaml'
    bad.write_text('primitive_selector: {ros__parameters: {alpha: 1.0}}\n')
    assert experiment.main(['--database', str(database), '--agent', str(bad)]) == 2
    assert f'{bad}: no primitive_selector weights' in capsys.readouterr().err


def test_a_database_built_for_another_layout_is_refused_naming_both(tmp_path: Path, capsys) -> None:
    database = tmp_path / 'observed.db'
    write_observed(database)
    moved = tmp_path / 'moved.yaml'  # the same schema, another board: here only its name differs
    moved.write_text(LAYOUT_FILE.read_text().replace('name: serpentine', 'name: moved'))
    assert experiment.main(['--database', str(database), '--layout', str(moved)]) == 2
    assert "was built for 'serpentine.yaml'" in (err := capsys.readouterr().err) and "not for 'moved.yaml'" in err
