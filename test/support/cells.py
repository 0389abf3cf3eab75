"""The shipped cells, adapted for a test: a private motor-board link and chosen parameter overrides."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import yaml

from support.ros_graph import REPO_ROOT

SYNCHRONOUS_LINK_TIMEOUT_S = 10.0
"""maze_driver's largest ``link_timeout_s``."""


def maze_cell(tmp_path: Path, *, cell: str = 'maze_sim', config_dir: Path = REPO_ROOT / 'config',
              sim: dict[str, Any] | None = None, driver: dict[str, Any] | None = None,
              tracker: dict[str, Any] | None = None, nodes: dict[str, dict[str, Any]] | None = None) -> Path:
    """``config/cells/<cell>.yaml`` with a link path of its own, so test runs never share a device.

    ``nodes`` overrides parameters of any other node of the cell, by node name. On a synchronous
    simulator the driver's link timeout is the longest there is: the simulator waits for the
    driver's every answer, and a busy machine that pauses the simulator must not read as a
    pulled cable (which drops the driver to hold and ruins the game).
    """
    document = yaml.safe_load((config_dir / 'cells' / f'{cell}.yaml').read_text())
    link = str(tmp_path / 'maze_board')
    sim = sim or {}
    lockstep = {'link_timeout_s': SYNCHRONOUS_LINK_TIMEOUT_S} if sim.get('time_mode') == 'synchronous' else {}
    overrides = {'maze_sim': {'link_path': link, **sim}, 'maze_driver': {'port': link, **lockstep, **(driver or {})},
                 'blob_tracker': tracker or {}, **(nodes or {})}
    return _write(tmp_path, document, overrides)


def hockey_cell(tmp_path: Path, *, port: int, cell: str = 'hockey_sim', sim: dict[str, Any] | None = None,
                nodes: dict[str, dict[str, Any]] | None = None, config_dir: Path = REPO_ROOT / 'config',
                add: list[dict[str, Any]] | None = None) -> Path:
    """``config/cells/<cell>.yaml`` with the joint controller on a UDP ``port`` of its own, and the nodes ``add`` adds.

    On a synchronous simulator the driver's link timeout is the longest there is, as for the maze.
    """
    document = yaml.safe_load((config_dir / 'cells' / f'{cell}.yaml').read_text())
    document['nodes'] += add or []
    address = f'udp://127.0.0.1:{port}'
    sim = sim or {}
    lockstep = {'link_timeout_s': SYNCHRONOUS_LINK_TIMEOUT_S} if sim.get('time_mode') == 'synchronous' else {}
    nodes = nodes or {}
    overrides = {**nodes, 'hockey_sim': {'controller_address': address, **sim},
                 'arm_driver': {'address': address, **lockstep, **nodes.get('arm_driver', {})}}
    return _write(tmp_path, document, overrides)


def _write(tmp_path: Path, document: dict[str, Any], overrides: dict[str, dict[str, Any]]) -> Path:
    for node in document['nodes']:
        node['parameters'] = {**node.get('parameters', {}), **overrides.get(node['name'], {})}
    path = tmp_path / 'cells' / f"{document['cell']}.yaml"
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(yaml.safe_dump(document))
    return path
