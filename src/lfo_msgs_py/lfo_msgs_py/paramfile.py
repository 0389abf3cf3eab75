"""Reading a node's own section of a ROS 2 parameter file without ROS.

Only the sections named after the node (``node`` or ``/node``) are read; wildcard sections
(``/**``) are not applied here.

Tools and tests that compose cores in one process (no rclpy) take the same YAML files the nodes
get with ``--params-file``; a process running several nodes shares its own section out to them.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

__all__ = ['node_parameters']


def node_parameters(document: Mapping[str, Any] | None, node: str) -> dict[str, Any]:
    """The ``ros__parameters`` a file gives ``node`` (under ``node`` or ``/node``), nested keys dotted."""
    values: dict[str, Any] = {}
    for key in (node, f'/{node}'):
        section = (document or {}).get(key) or {}
        values.update(_flatten(section.get('ros__parameters') or {}))
    return values


def _flatten(tree: Mapping[str, Any], prefix: str = '') -> dict[str, Any]:
    flat: dict[str, Any] = {}
    for key, value in tree.items():
        if isinstance(value, Mapping):
            flat.update(_flatten(value, f'{prefix}{key}.'))
        else:
            flat[f'{prefix}{key}'] = value
    return flat
