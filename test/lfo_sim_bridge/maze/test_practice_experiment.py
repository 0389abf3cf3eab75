"""Learning from practice in one process: a bad action is found out and given up; the experiment's outputs."""

from __future__ import annotations

import csv
import dataclasses
from pathlib import Path

from lfo_msgs_py.config import resolve_config_path
from lfo_primitives_ros.framework.database import PrimitiveDatabase
from lfo_sim_bridge.maze import practice_experiment
from lfo_sim_bridge.maze.cell import CellParams
from lfo_sim_bridge.maze.practice_experiment import Job, Phase, play_job
from support.primitives import BAGS, LAYOUT_FILE, recognised, write_observed
from support.ros_graph import REPO_ROOT


def test_an_action_observed_to_be_fast_that_is_not_is_tried_found_out_and_given_up(tmp_path: Path) -> None:
    database = tmp_path / 'observed.db'
    write_observed(database)
    first = recognised(BAGS[0]).instances[0]
    assert first.kind == 'leave_corner'
    with PrimitiveDatabase(database) as db:
        # At the start corner, a "demonstration" that leaves it in 1 s by tilting the marble back into it.
        bad = db.add(dataclasses.replace(first, sub_goal={**first.sub_goal, 'bx': -first.sub_goal['bx'],
                                                          'vx': -first.sub_goal['vx']}, source='misleading'),
                     value=1.0)
        good = int(db.snapshot().ids[0])  # ``first`` itself, the first point stored
    job = Job(experiment='test', phases=(Phase(agent='practice', games=4, first_seed=3, trial=1),), database=database,
              learn_into=tmp_path / 'practice.db', layout=resolve_config_path('maze/layouts/serpentine.yaml'),
              agent_file=resolve_config_path('maze/agent.yaml'), cell=CellParams())
    rows = play_job(job, lambda label, simulated_s: None)
    costs = [row.record.cost_s for row in rows]
    assert costs[0] > 40.0  # stuck in the corner, paying for it
    assert costs[-1] < 30.0 and rows[-1].record.stuck == rows[-1].record.falls == 0  # as fast as observed play
    with PrimitiveDatabase(tmp_path / 'practice.db') as db:
        values = dict(zip(db.snapshot().ids.tolist(), db.snapshot().values.tolist(), strict=True))
    assert values[bad] > values[good]  # what practice taught: that "fast" action is worse than the observed one


def test_the_experiment_writes_every_game_the_curves_with_intervals_the_protocol_per_variant(tmp_path: Path,
                                                                                            capsys) -> None:
    database = tmp_path / 'observed.db'
    write_observed(database)
    out = tmp_path / 'results'
    variants = [str(REPO_ROOT / 'config/maze/variants' / name) for name in ('level_offset.yaml', 'actuator.yaml')]
    assert practice_experiment.main(['--database', str(database), '--out', str(out), '--trials', '1', '--runs', '2',
                                     '--protocol', '1', '2', '1', '--workers', '2', '--variants', *variants]) == 0
    printed = capsys.readouterr()
    rows = list(csv.DictReader((out / 'games.csv').open()))
    protocol = [('protocol', 'observation')] + [('protocol', 'practice')] * 2 + [('protocol', 'practised')]
    assert [(row['experiment'], row['agent']) for row in rows] == \
        [('demonstration', 'person')] * 3 + [('fig6', 'observation')] * 6 + [('fig6', 'practice')] * 6 + protocol * 2
    assert [row['seed'] for row in rows[3:15]] == ['0', '1', '2', '10000', '10001', '10002'] * 2  # same boards
    assert [row['replicate'] for row in rows[3:9]] == ['0'] * 3 + ['1'] * 3
    assert [row['variant'] for row in rows[15:]] == ['level_offset'] * 4 + ['actuator'] * 4
    assert {row['variant'] for row in rows[3:15]} == {'nominal'}  # Fig. 6 on the --variant board, nominal by default
    assert all(row['completed'] == 'True' for row in rows)
    assert int(rows[14]['points']) > int(rows[12]['points'])  # the practising agent's database grew as it played
    fig6 = list(csv.DictReader((out / 'fig6.csv').open()))
    assert [(row['agent'], row['trial'], row['runs']) for row in fig6] == [('observation', '1', '2'), ('practice', '1', '2')]
    for row in fig6:  # each trial's mean 3-game cost over the runs, inside its interval
        assert float(row['ci95_low_s']) <= float(row['mean_cost_s']) <= float(row['ci95_high_s'])
    table = list(csv.DictReader((out / 'protocol.csv').open()))
    assert [(row['variant'], row['phase'], row['games']) for row in table] == \
        [(v, p, g) for v in ('level_offset', 'actuator') for p, g in (('observation', '1'), ('practice', '2'),
                                                                     ('practised', '1'))]
    assert (out / 'fig6.png').read_bytes()[:8] == b'\x89PNG\r\n\x1a\n'
    assert 'last minus first [95 % interval]' in printed.out and 'level_offset' in printed.out
    assert '20/20 games' in printed.err  # the progress line
    with PrimitiveDatabase(out / 'protocol_actuator.db') as db:
        assert db.snapshot().origins.count('practice') > 0


def test_inputs_that_cannot_be_used_are_named(tmp_path: Path, capsys) -> None:
    assert practice_experiment.main(['--database', str(tmp_path / 'none.db')]) == 2
    assert 'no primitive database at' in capsys.readouterr().err
    database = tmp_path / 'observed.db'
    write_observed(database)
    assert practice_experiment.main(['--database', str(database), '--bags', str(tmp_path)]) == 2
    assert 'not a rosbag2 bag' in capsys.readouterr().err
    (tmp_path / 'bad.yaml').write_text('maze_sim:\n  ros__parameters:\n    variant:\n      name: bad\n')
    assert practice_experiment.main(['--database', str(database), '--variant', str(tmp_path / 'bad.yaml')]) == 2
    assert "'variant.description' is missing" in capsys.readouterr().err
    moved = tmp_path / 'moved.yaml'  # another board of the same schema: the database's points are not on it
    moved.write_text(LAYOUT_FILE.read_text().replace('name: serpentine', 'name: moved'))
    assert practice_experiment.main(['--database', str(database), '--layout', str(moved)]) == 2
    assert "was built for 'serpentine.yaml'" in (err := capsys.readouterr().err) and "not for 'moved.yaml'" in err
