"""Cell descriptions: which nodes make up a cell, with which parameters, and what happens when one exits.

One YAML file per cell, ``config/cells/<cell>.yaml``, is the single description that both the
``cell`` supervisor (this machine) and the launch files (a robot PC with ``ros2 launch``) start::

    cell: maze_sim                      # must match the file name
    description: Simulated marble maze cell.
    use_sim_time: true                  # passed to every node, which can override it
    nodes:
      - name: sim_clock                 # the node's name in the graph (__node remapping)
        package: lfo_sim_bridge
        executable: sim_clock           # as `ros2 run lfo_sim_bridge sim_clock`
        params_files: [maze/sim_clock.yaml]   # relative to the config directory
        parameters: {}                  # applied after the files
        remappings: {}                  # from: to
        required: true                  # its exit stops the whole cell
        respawn: false                  # restart it when it exits (not with required)
        respawn_delay: 1.0              # seconds before a restart
        nice: 0                         # its scheduling priority, -20 (first) to 19; below 0 needs CAP_SYS_NICE

Loading checks everything a typo could break (unknown or missing keys, wrong types, duplicate
node names, parameter files that do not exist) and raises :class:`CellDescriptionError` naming
the file, the node and the key, before any process is started.

This module is plain Python: it imports neither rclpy nor launch.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

from lfo_msgs_py.config import ConfigNotFound
from lfo_msgs_py.config import config_dir as installed_config_dir

__all__ = [
    'CellDescription',
    'CellDescriptionError',
    'NodeDescription',
    'ParamValue',
    'dds_profile_path',
    'default_config_dir',
    'load_cell',
    'write_overrides',
]

ParamValue = bool | int | float | str | list[bool] | list[int] | list[float] | list[str]

_TOKEN = re.compile(r'^[A-Za-z][A-Za-z0-9_]*$')
_TOPIC = re.compile(r'^~?/?[A-Za-z_][A-Za-z0-9_/]*$')
_NODE_KEYS = {
    'name', 'package', 'executable', 'params_files', 'parameters', 'remappings',
    'required', 'respawn', 'respawn_delay', 'nice',
}
_CELL_KEYS = {'cell', 'description', 'use_sim_time', 'nodes'}


class CellDescriptionError(ValueError):
    """A cell description that cannot be started as written."""


@dataclass(frozen=True, kw_only=True)
class NodeDescription:
    """One node of a cell, with its parameter files resolved to absolute paths."""

    name: str
    package: str
    executable: str
    params_files: tuple[Path, ...]
    parameters: dict[str, ParamValue]
    remappings: tuple[tuple[str, str], ...]
    required: bool
    respawn: bool
    respawn_delay_s: float
    nice: int = 0
    """The process's niceness: a camera-to-command path at -10 is not held back by CPU-bound processes beside the
    cell (at 0, each stall of a tenth of a second cost the agent falls). Where lowering it is not allowed, ``nice``
    says so in the node's output and the node runs at its parent's."""


@dataclass(frozen=True, kw_only=True)
class CellDescription:
    name: str
    description: str
    source: Path
    config_dir: Path
    nodes: tuple[NodeDescription, ...]


def default_config_dir() -> Path:
    """The installed ``config/`` (``share/lfo_bringup/config``), as every node resolves it."""
    try:
        return installed_config_dir()
    except ConfigNotFound as error:
        raise CellDescriptionError(f'{error}; or pass --config-dir') from None


def dds_profile_path(config_dir: Path) -> Path:
    """The Fast DDS profile every process of the project uses (large shared-memory segments)."""
    return config_dir / 'dds' / 'fastdds_profile.xml'


def _expect(value: Any, kind: type | tuple[type, ...], where: str, what: str) -> Any:
    kinds = kind if isinstance(kind, tuple) else (kind,)
    # bool is an int to isinstance; `respawn_delay: true` is a typo, not one second.
    if not isinstance(value, kinds) or (isinstance(value, bool) and bool not in kinds):
        raise CellDescriptionError(f'{where}: {what} must be {_kind_name(kinds)}, got {value!r}')
    return value


def _kind_name(kinds: tuple[type, ...]) -> str:
    return ' or '.join({bool: 'true/false', int: 'an integer', float: 'a number', str: 'a string',
                        list: 'a list', dict: 'a mapping'}[k] for k in kinds)


def _keys(entry: dict[str, Any], allowed: set[str], required: set[str], where: str) -> None:
    unknown = sorted(set(entry) - allowed)
    if unknown:
        raise CellDescriptionError(
            f'{where}: unknown key(s) {", ".join(unknown)}; allowed: {", ".join(sorted(allowed))}'
        )
    missing = sorted(required - set(entry))
    if missing:
        raise CellDescriptionError(f'{where}: missing key(s) {", ".join(missing)}')


def _param_value(value: Any, where: str) -> ParamValue:
    scalar = (bool, int, float, str)
    if isinstance(value, list):
        if not value or len({type(v) for v in value}) != 1 or not isinstance(value[0], scalar):
            raise CellDescriptionError(f'{where}: a list parameter must be non-empty and of one scalar type')
        return value
    _expect(value, scalar, where, 'a parameter value')
    if isinstance(value, float) and not math.isfinite(value):
        raise CellDescriptionError(f'{where}: {value!r} is not a finite number')
    return value


def _node(entry: Any, index: int, cell_use_sim_time: bool | None, config_dir: Path, source: Path) -> NodeDescription:
    where = f'{source}: nodes[{index}]'
    _expect(entry, dict, where, 'a node')
    if isinstance(entry.get('name'), str):
        where = f"{where} ('{entry['name']}')"
    _keys(entry, _NODE_KEYS, {'name', 'package', 'executable'}, where)
    for key in ('name', 'package', 'executable'):
        if not _TOKEN.match(_expect(entry[key], str, where, key)):
            raise CellDescriptionError(f'{where}: {key} {entry[key]!r} is not a valid ROS name token')

    files = []
    for name in _expect(entry.get('params_files', []), list, where, 'params_files'):
        path = config_dir / _expect(name, str, where, 'a params_files entry')
        if not path.is_file():
            raise CellDescriptionError(f'{where}: parameter file {name!r} does not exist (looked for {path})')
        files.append(path)

    parameters: dict[str, ParamValue] = {}
    if cell_use_sim_time is not None:
        parameters['use_sim_time'] = cell_use_sim_time
    for key, value in _expect(entry.get('parameters', {}), dict, where, 'parameters').items():
        parameters[_expect(key, str, where, 'a parameter name')] = _param_value(value, f'{where}: parameter {key!r}')

    remappings = []
    for old, new in _expect(entry.get('remappings', {}), dict, where, 'remappings').items():
        for topic in (old, new):
            if not isinstance(topic, str) or not _TOPIC.match(topic):
                raise CellDescriptionError(f'{where}: remapping {old!r}: {new!r} is not a pair of topic names')
        remappings.append((old, new))

    required = _expect(entry.get('required', False), bool, where, 'required')
    respawn = _expect(entry.get('respawn', False), bool, where, 'respawn')
    if required and respawn:
        raise CellDescriptionError(
            f'{where}: required and respawn exclude each other (a required node stops the cell '
            'when it exits; a respawned one is restarted)'
        )
    delay = float(_expect(entry.get('respawn_delay', 1.0), (int, float), where, 'respawn_delay'))
    if not 0.0 <= delay <= 3600.0:
        raise CellDescriptionError(f'{where}: respawn_delay {delay} must be within [0, 3600] s')
    nice = _expect(entry.get('nice', 0), int, where, 'nice')
    if not -20 <= nice <= 19:
        raise CellDescriptionError(f'{where}: nice {nice} must be within [-20, 19]')
    return NodeDescription(
        name=entry['name'],
        package=entry['package'],
        executable=entry['executable'],
        params_files=tuple(files),
        parameters=parameters,
        remappings=tuple(remappings),
        required=required,
        respawn=respawn,
        respawn_delay_s=delay,
        nice=nice,
    )


def write_overrides(node: NodeDescription, directory: Path) -> Path:
    """A parameter file holding the node's ``parameters``, keyed by its name, for after its own files.

    Keyed by the node's name because rcl lets node-named entries of any file win over wildcard
    ones, and ``-p name:=value`` counts as a wildcard: overrides given that way would lose to the
    parameter files. The ``cell`` supervisor and the launch files both pass this file last.
    """
    path = directory / f'{node.name}.overrides.yaml'
    path.write_text(yaml.safe_dump({node.name: {'ros__parameters': dict(node.parameters)}}, sort_keys=True))
    return path


def load_cell(cell: str, *, config_dir: Path | None = None) -> CellDescription:
    """Load and check a cell by name (``maze_sim``) or by the path of its YAML file.

    Parameter files are resolved against ``config_dir``, by default the installed ``config/``.
    """
    config_dir = (config_dir or default_config_dir()).resolve()
    by_path = cell.endswith(('.yaml', '.yml')) or '/' in cell
    source = Path(cell).resolve() if by_path else config_dir / 'cells' / f'{cell}.yaml'
    if not source.is_file():
        known = sorted(p.stem for p in (config_dir / 'cells').glob('*.yaml'))
        raise CellDescriptionError(f'no cell description {source}; known cells: {", ".join(known) or "none"}')
    try:
        document = yaml.safe_load(source.read_text())
    except yaml.YAMLError as error:
        raise CellDescriptionError(f'{source}: not valid YAML ({error})') from None
    where = str(source)
    _expect(document, dict, where, 'the document')
    _keys(document, _CELL_KEYS, {'cell', 'nodes'}, where)
    name = _expect(document['cell'], str, where, 'cell')
    if name != source.stem:
        raise CellDescriptionError(f'{where}: cell {name!r} does not match the file name {source.stem!r}')
    use_sim_time = document.get('use_sim_time')
    if use_sim_time is not None:
        _expect(use_sim_time, bool, where, 'use_sim_time')
    entries = _expect(document['nodes'], list, where, 'nodes')
    if not entries:
        raise CellDescriptionError(f'{where}: nodes is empty; a cell needs at least one node')
    nodes = tuple(_node(entry, i, use_sim_time, config_dir, source) for i, entry in enumerate(entries))
    names = [node.name for node in nodes]
    duplicates = sorted({n for n in names if names.count(n) > 1})
    if duplicates:
        raise CellDescriptionError(f'{where}: node name(s) {", ".join(duplicates)} used more than once')
    return CellDescription(
        name=name,
        description=_expect(document.get('description', ''), str, where, 'description'),
        source=source,
        config_dir=config_dir,
        nodes=nodes,
    )
