"""The architecture the layout promises: algorithms and the message layer never import rclpy."""

from __future__ import annotations

import subprocess
import sys

from support.ros_graph import REPO_ROOT

SRC = REPO_ROOT / 'src'


def _core_modules() -> list[str]:
    """Every module outside the ROS adapter folders (``nodes/``, ``ros/``, the task ``bindings/``)."""
    modules = []
    paths = sorted(path for package in SRC.iterdir() for path in (package / package.name).glob('**/*.py'))
    for path in paths:
        parts = path.relative_to(SRC).with_suffix('').parts[1:]
        if {'nodes', 'ros', 'bindings'} & set(parts):
            continue
        modules.append('.'.join(p for p in parts if p != '__init__'))
    return modules


def test_core_modules_never_import_rclpy() -> None:
    modules = _core_modules()
    assert 'lfo_msgs_py.codecs' in modules and 'lfo_bringup.supervisor' in modules
    check = (
        'import importlib, sys\n'
        f'for name in {modules!r}:\n'
        '    importlib.import_module(name)\n'
        '    assert "rclpy" not in sys.modules, f"{name} imports rclpy"\n'
    )
    result = subprocess.run([sys.executable, '-c', check], capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
