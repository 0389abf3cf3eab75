"""Cell descriptions: the shipped cell loads, and every kind of mistake is named before anything starts."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from lfo_bringup.description import CellDescriptionError, load_cell
from support.ros_graph import REPO_ROOT

CONFIG = REPO_ROOT / 'config'


def test_the_shipped_maze_cell_loads() -> None:
    cell = load_cell('maze_sim', config_dir=CONFIG)
    sim = next(node for node in cell.nodes if node.name == 'maze_sim')
    assert (sim.package, sim.executable, sim.required) == ('lfo_sim_bridge', 'maze_sim', True)
    assert sim.params_files == ((CONFIG / 'maze' / 'cell.yaml').resolve(), (CONFIG / 'maze' / 'sim.yaml').resolve())
    assert all(node.parameters['use_sim_time'] is True for node in cell.nodes)


def test_the_agent_cells_run_every_node_ahead_of_processes_beside_them() -> None:
    # The camera-to-command path ahead of CPU-bound processes; the rest of the cell with it, or its referee (at 0
    # beside nodes at -10 in synchronous time) came up after game 1 had started and judged it from a late start.
    for name in ('maze_agent', 'maze_practice'):
        nice = {node.name: node.nice for node in load_cell(name, config_dir=CONFIG).nodes}
        assert {'maze_sim', 'maze_driver', 'blob_tracker', 'primitive_selector', 'primitive_controllers', 'referee'} <= set(nice)
        assert all(value < 0 for value in nice.values()), nice


def _write(tmp_path: Path, document: object, name: str = 'lab') -> str:
    (tmp_path / 'cells').mkdir(exist_ok=True)
    path = tmp_path / 'cells' / f'{name}.yaml'
    path.write_text(yaml.safe_dump(document))
    return str(path)


NODE = {'name': 'clock', 'package': 'lfo_sim_bridge', 'executable': 'sim_clock'}


@pytest.mark.parametrize(
    ('document', 'reason'),
    [
        ([], 'the document must be a mapping'),
        ({'nodes': [NODE]}, 'missing key(s) cell'),
        ({'cell': 'lab', 'nodes': [NODE], 'extra': 1}, 'unknown key(s) extra'),
        ({'cell': 'other', 'nodes': [NODE]}, "cell 'other' does not match the file name 'lab'"),
        ({'cell': 'lab', 'nodes': []}, 'nodes is empty'),
        ({'cell': 'lab', 'use_sim_time': 'yes', 'nodes': [NODE]}, 'use_sim_time must be true/false'),
        ({'cell': 'lab', 'nodes': [{**NODE, 'respwan': True}]}, "nodes[0] ('clock'): unknown key(s) respwan"),
        ({'cell': 'lab', 'nodes': [{'name': 'clock', 'package': 'lfo_sim_bridge'}]}, 'missing key(s) executable'),
        ({'cell': 'lab', 'nodes': [{**NODE, 'name': 'my clock'}]}, "name 'my clock' is not a valid ROS name token"),
        ({'cell': 'lab', 'nodes': [NODE, NODE]}, 'node name(s) clock used more than once'),
        ({'cell': 'lab', 'nodes': [{**NODE, 'params_files': ['nope.yaml']}]}, "parameter file 'nope.yaml' does not exist"),
        ({'cell': 'lab', 'nodes': [{**NODE, 'required': True, 'respawn': True}]}, 'required and respawn exclude'),
        ({'cell': 'lab', 'nodes': [{**NODE, 'respawn_delay': True}]}, 'respawn_delay must be an integer or a number'),
        ({'cell': 'lab', 'nodes': [{**NODE, 'respawn_delay': -1}]}, 'respawn_delay -1.0 must be within'),
        ({'cell': 'lab', 'nodes': [{**NODE, 'nice': -21}]}, 'nice -21 must be within'),
        ({'cell': 'lab', 'nodes': [{**NODE, 'nice': 1.5}]}, 'nice must be an integer'),
        ({'cell': 'lab', 'nodes': [{**NODE, 'parameters': {'rate_hz': None}}]}, "parameter 'rate_hz'"),
        ({'cell': 'lab', 'nodes': [{**NODE, 'parameters': {'rate_hz': float('nan')}}]}, 'not a finite number'),
        ({'cell': 'lab', 'nodes': [{**NODE, 'parameters': {'ids': [1, 'a']}}]}, 'of one scalar type'),
        ({'cell': 'lab', 'nodes': [{**NODE, 'remappings': {'/clock': 'not a topic'}}]}, 'not a pair of topic names'),
    ],
)
def test_mistakes_are_named_with_file_node_and_key(tmp_path: Path, document: object, reason: str) -> None:
    path = _write(tmp_path, document)
    with pytest.raises(CellDescriptionError) as error:
        load_cell(path, config_dir=tmp_path)
    assert reason in str(error.value)
    assert path in str(error.value)


def test_a_file_that_is_not_yaml_is_refused(tmp_path: Path) -> None:
    path = tmp_path / 'cells' / 'lab.yaml'
    path.parent.mkdir()
    path.write_text('cell: [unclosed\n')
    with pytest.raises(CellDescriptionError, match='not valid YAML'):
        load_cell(str(path), config_dir=tmp_path)


def test_an_unknown_cell_lists_the_known_ones() -> None:
    known = 'hockey_agent, hockey_practice, hockey_sim, maze_agent, maze_practice, maze_sim'
    with pytest.raises(CellDescriptionError, match=f'known cells: {known}'):
        load_cell('tennis_sim', config_dir=CONFIG)


def test_node_parameters_override_the_cell_wide_sim_time(tmp_path: Path) -> None:
    path = _write(tmp_path, {'cell': 'lab', 'use_sim_time': True,
                             'nodes': [{**NODE, 'parameters': {'use_sim_time': False, 'rate_hz': 100.0}},
                                       {**NODE, 'name': 'other'}]})
    first, second = load_cell(path, config_dir=tmp_path).nodes
    assert first.parameters == {'use_sim_time': False, 'rate_hz': 100.0}
    assert second.parameters == {'use_sim_time': True}
