"""The launch_ros form of a cell description, for ``ros2 launch`` on a robot PC.

Launch files stay one line over :func:`cell_launch_description`, so the nodes, parameter files,
remappings, ``required`` (a Shutdown on exit), ``respawn`` and ``nice`` (a ``nice -n`` prefix) that
``ros2 launch`` starts are exactly those the ``cell`` supervisor starts from the same YAML file.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path
from typing import Any

from lfo_bringup.description import dds_profile_path, load_cell, write_overrides

__all__ = ['cell_launch_description']


def cell_launch_description(cell_name: str) -> Any:
    """A ``launch.LaunchDescription`` starting every node of ``cell_name``."""
    from launch import LaunchDescription
    from launch.actions import SetEnvironmentVariable, Shutdown
    from launch_ros.actions import Node

    cell = load_cell(cell_name)
    overrides = Path(tempfile.mkdtemp(prefix=f'{cell.name}-launch-'))
    actions: list[Any] = []
    if 'FASTRTPS_DEFAULT_PROFILES_FILE' not in os.environ:
        actions.append(SetEnvironmentVariable('FASTRTPS_DEFAULT_PROFILES_FILE', str(dds_profile_path(cell.config_dir))))
    for node in cell.nodes:
        actions.append(
            Node(
                package=node.package,
                executable=node.executable,
                name=node.name,
                parameters=[str(path) for path in (*node.params_files, write_overrides(node, overrides))],
                remappings=list(node.remappings),
                respawn=node.respawn,
                respawn_delay=node.respawn_delay_s,
                on_exit=Shutdown(reason=f"required node '{node.name}' exited") if node.required else None,
                output='screen',
                prefix=f'nice -n {node.nice}' if node.nice else None,
            )
        )
    return LaunchDescription(actions)
