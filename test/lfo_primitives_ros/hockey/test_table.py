"""The table file: the shipped one is the challenge's table; a bad one is refused naming the file and the key."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from lfo_primitives_ros.hockey.table import TableError, load_table
from support.ros_graph import REPO_ROOT

SHIPPED = REPO_ROOT / 'config' / 'hockey' / 'table.yaml'


def test_the_shipped_table_is_the_challenge_table() -> None:
    table = load_table(SHIPPED)
    assert (table.length, table.width, table.goal_width) == (1.948, 1.038, 0.25)
    assert (table.puck_radius, table.mallet_radius) == (0.03165, 0.04815)
    assert 0.01 <= table.puck_mass <= 0.02
    assert table.robot_goal_x == -0.974 and table.person_goal_x == 0.974


def _write(tmp_path: Path, change) -> Path:
    document = yaml.safe_load(SHIPPED.read_text())
    change(document)
    path = tmp_path / 'table.yaml'
    path.write_text(yaml.safe_dump(document))
    return path


@pytest.mark.parametrize(('change', 'message'), [
    (lambda d: d['puck'].pop('radius'), 'missing key.*puck.radius'),
    (lambda d: d.pop('rim'), 'missing key.*rim'),
    (lambda d: d['surface'].update(length='long'), 'surface.length must be a finite number'),
    (lambda d: d['surface'].update(width=-1.0), r'surface.width = -1.0 is outside'),
    (lambda d: d.update(goal_width=1.2), 'goal_width 1.2 m is not narrower than the table'),
    (lambda d: d['rim'].update(restitution=1.5), 'rim.restitution = 1.5 is outside'),
    (lambda d: d['mallet'].update(colour='red'), 'unknown key.*mallet.colour'),
    (lambda d: d.update(version=2), 'version 2'),
])
def test_a_bad_table_is_refused_naming_the_file_and_the_key(tmp_path: Path, change, message: str) -> None:
    path = _write(tmp_path, change)
    with pytest.raises(TableError, match=message) as error:
        load_table(path)
    assert str(path) in str(error.value)


def test_an_unreadable_file_is_refused(tmp_path: Path) -> None:
    with pytest.raises(TableError, match='cannot read'):
        load_table(tmp_path / 'missing.yaml')
