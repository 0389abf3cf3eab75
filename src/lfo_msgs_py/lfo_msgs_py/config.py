"""Where the installed ``config/`` is, found through the ament index rather than through an import.

Nodes and tools take file parameters (layouts, calibrations, parameter files) that may be relative,
``maze/layouts/serpentine.yaml``, so one parameter file works on any machine the workspace is
installed on. The package that installs the config (``lfo_bringup``, which starts every other
package's nodes) registers the directory as an ``lfo_config`` resource in the ament index, whose
content is the directory relative to its prefix. Asking the index keeps dependencies one way:
the packages whose nodes a cell starts never import the package that starts them.

Plain Python: it imports ament_index_python, not rclpy.
"""

from __future__ import annotations

import os
from pathlib import Path

from ament_index_python.resources import get_resource, get_resources

__all__ = ['RESOURCE_TYPE', 'ConfigNotFound', 'config_dir', 'resolve_config_path']

RESOURCE_TYPE = 'lfo_config'


class ConfigNotFound(FileNotFoundError):
    """No installed config directory, or more than one: a relative path cannot be resolved."""


def config_dir() -> Path:
    """The config directory the one package registering an ``lfo_config`` resource installed."""
    registered = get_resources(RESOURCE_TYPE)
    if len(registered) != 1:
        searched = [str(Path(p) / 'share' / 'ament_index' / 'resource_index' / RESOURCE_TYPE)
                    for p in os.environ.get('AMENT_PREFIX_PATH', '').split(os.pathsep) if p]
        found = f'{len(registered)} register one ({", ".join(sorted(registered))})' if registered else 'no package registers one'
        raise ConfigNotFound(
            f"no single installed config directory: {found} in {', '.join(searched) or 'AMENT_PREFIX_PATH (unset)'}; "
            'source install/setup.bash (lfo_bringup installs it) or give an absolute path'
        )
    [package] = registered
    content, prefix = get_resource(RESOURCE_TYPE, package)
    path = Path(prefix) / content.strip()
    if not path.is_dir():
        raise ConfigNotFound(f'{package} registers {path} as the config directory, but there is no such directory')
    return path


def resolve_config_path(path: str | Path) -> Path:
    """An absolute path as given; a relative one inside the installed config directory."""
    path = Path(path)
    if path.is_absolute():
        return path
    try:
        return config_dir() / path
    except ConfigNotFound as error:
        raise ConfigNotFound(f"cannot resolve the relative path '{path}': {error}") from None
