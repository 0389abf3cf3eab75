"""Package dependencies run one way, and every package.xml states what its package imports or starts.

What a package needs is read from what it does, not from what it says: every module its Python
files import (an ast walk, so imports inside functions and launch files count; ``setup.py`` is
the build's, not the package's) and every package whose executables its cell descriptions
(``config/cells/*.yaml`` of the config it installs) or its launch files (``package='...'``) start.
Interface names (``sensor_msgs/msg/Image``, which topics import by name) count as imports.
Each is mapped to what package.xml names: a first-party package or a ROS package (anything in the
ament index, and the ``launch`` packages test/stubs stands in for) by name, a third-party module by
its rosdep key. ``rosdep install`` on a robot PC installs exactly what package.xml declares, so a
missing key is a node that fails to start there and an unused one is a dependency nobody can remove.
First-party dependencies, needed or declared, must form no cycle and follow ``LAYERS``.
"""

from __future__ import annotations

import ast
import graphlib
import itertools
import re
import sys
import xml.etree.ElementTree as ET
from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path

import yaml
from ament_index_python.packages import get_packages_with_prefixes

from support.ros_graph import REPO_ROOT

SRC = REPO_ROOT / 'src'
STUBS = REPO_ROOT / 'test' / 'stubs'
# The one way dependencies run (the README's layout): a package may depend on packages of earlier
# layers only. Vision and the framework are independent of each other, so the hockey cell can take
# either alone; bring-up starts everything, so nothing may depend on it.
LAYERS = (('lfo_msgs_py',), ('lfo_vision', 'lfo_primitives_ros'), ('lfo_sim_bridge',), ('lfo_bringup',))

# Python modules to their rosdep keys (rosdistro's rosdep/base.yaml and python.yaml).
ROSDEP_KEYS = {
    'cv2': 'python3-opencv',
    'matplotlib': 'python3-matplotlib',
    'numpy': 'python3-numpy',
    'pinocchio': 'pinocchio',  # ros-jazzy-pinocchio on a robot PC
    'scipy': 'python3-scipy',
    'serial': 'python3-serial',
    'yaml': 'python3-yaml',
}
# Modules rosdep has no key for: installed by hand, as the README's robot-PC steps say.
NOT_IN_ROSDEP = {'rosbags': 'pip install rosbags', 'mujoco': 'pip install mujoco'}
_DEPEND_TAGS = ('depend', 'exec_depend')
_INTERFACE = re.compile(r'^[a-z][a-z0-9_]*/(msg|srv|action)/[A-Z][A-Za-z0-9]*$')


@dataclass
class Package:
    """What a package declares in package.xml and what its files show it needs (key: where it was seen)."""

    name: str
    declared: set[str]
    needed: dict[str, str] = field(default_factory=dict)


def _first_party(src: Path) -> list[str]:
    return sorted(p.name for p in src.iterdir() if (p / 'package.xml').is_file())


def _declared(package_xml: Path) -> set[str]:
    root = ET.parse(package_xml).getroot()
    return {element.text.strip() for tag in _DEPEND_TAGS for element in root.iter(tag) if element.text}


def _imports(path: Path) -> Iterable[tuple[str, int]]:
    """Top-level names of the absolute imports in one file, with their line numbers."""
    for node in ast.walk(ast.parse(path.read_text(), filename=str(path))):
        if isinstance(node, ast.Import):
            for alias in node.names:
                yield alias.name.split('.')[0], node.lineno
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            yield node.module.split('.')[0], node.lineno


def _interfaces(path: Path) -> Iterable[tuple[str, int]]:
    """Interfaces named by string (``'rosgraph_msgs/msg/Clock'``), which ``TopicSpec.msg_class`` imports."""
    for node in ast.walk(ast.parse(path.read_text(), filename=str(path))):
        if isinstance(node, ast.Constant) and isinstance(node.value, str) and _INTERFACE.match(node.value):
            yield node.value, node.lineno


def _started_by_python(path: Path) -> Iterable[tuple[str, int]]:
    """Packages a launch file starts: ``Node(package='pkg', ...)`` and the like, with literal names."""
    for node in ast.walk(ast.parse(path.read_text(), filename=str(path))):
        if isinstance(node, ast.Call):
            for keyword in node.keywords:
                if keyword.arg == 'package' and isinstance(keyword.value, ast.Constant) and isinstance(keyword.value.value, str):
                    yield keyword.value.value, node.lineno


def _started_by_cells(package_dir: Path) -> Iterable[tuple[str, str]]:
    """Packages whose nodes the cell descriptions this package installs start."""
    for cell in sorted((package_dir / 'config' / 'cells').glob('*.yaml')):
        for node in (yaml.safe_load(cell.read_text()) or {}).get('nodes', []):
            yield node['package'], f'config/cells/{cell.name} (node {node["name"]!r})'


class Resolver:
    """Turns a top-level module name into the name package.xml must declare, or says why it cannot."""

    def __init__(self, first_party: Iterable[str]) -> None:
        self.first_party = set(first_party)
        self.ros_packages = set(get_packages_with_prefixes()) | {p.name for p in STUBS.iterdir() if p.is_dir()}

    def key(self, module: str) -> str | None:
        """None for what needs no declaration (the standard library, modules rosdep cannot install)."""
        if module in sys.stdlib_module_names or module in NOT_IN_ROSDEP:
            return None
        if module in self.first_party or module in self.ros_packages:
            return module
        if module in ROSDEP_KEYS:
            return ROSDEP_KEYS[module]
        raise LookupError(f"module {module!r} is neither first-party, a ROS package nor in ROSDEP_KEYS: "
                          'add its rosdep key to ROSDEP_KEYS (or to NOT_IN_ROSDEP, with how to install it)')


def analyse(src: Path, resolver: Resolver) -> tuple[dict[str, Package], list[str]]:
    """Every first-party package under ``src`` with what it declares and needs, and the modules that could not be mapped."""
    packages: dict[str, Package] = {}
    unknown: list[str] = []
    for name in _first_party(src):
        package_dir = src / name
        package = packages[name] = Package(name=name, declared=_declared(package_dir / 'package.xml'))
        for path in sorted(package_dir.rglob('*.py')):
            if path.name == 'setup.py':
                continue
            where = path.relative_to(package_dir)
            for module, line in _imports(path):
                try:
                    key = resolver.key(module)
                except LookupError as error:
                    unknown.append(f'{name}: {where}:{line}: {error}')
                    continue
                if key is not None:
                    package.needed.setdefault(key, f'imports {module} ({where}:{line})')
            for interface, line in _interfaces(path):
                package.needed.setdefault(interface.split('/')[0], f'names {interface} ({where}:{line})')
            for started, line in _started_by_python(path):
                package.needed.setdefault(started, f'starts its nodes ({where}:{line})')
        for started, where in _started_by_cells(package_dir):
            package.needed.setdefault(started, f'starts its nodes ({where})')
        package.needed.pop(name, None)
    return packages, unknown


def declaration_problems(packages: dict[str, Package]) -> list[str]:
    problems = []
    for package in packages.values():
        for key, why in sorted(package.needed.items()):
            if key not in package.declared:
                problems.append(f'{package.name}: {why} but package.xml has no <exec_depend>{key}</exec_depend>')
        for key in sorted(package.declared - set(package.needed)):
            problems.append(f'{package.name}: package.xml declares {key}, which nothing in the package imports or starts')
    return problems


def cycle(packages: dict[str, Package]) -> list[str]:
    """A cycle among the first-party packages (what they need or declare), or [] when there is none."""
    graph = {name: {dep for dep in (*p.needed, *p.declared) if dep in packages} for name, p in packages.items()}
    try:
        graphlib.TopologicalSorter(graph).prepare()
    except graphlib.CycleError as error:
        return list(error.args[1])
    return []


def layering_problems(packages: dict[str, Package], layers: tuple[tuple[str, ...], ...]) -> list[str]:
    layer = {name: i for i, names in enumerate(layers) for name in names}
    problems = [f'{name}: in no layer of LAYERS; place it there' for name in sorted(set(packages) - set(layer))]
    for package in packages.values():
        if package.name not in layer:
            continue
        below = [name for name in layer if layer[name] < layer[package.name]]
        for dep in sorted({*package.needed, *package.declared} & set(packages)):
            if layer.get(dep, len(layers)) >= layer[package.name]:
                why = package.needed.get(dep, 'declares it in package.xml')
                problems.append(f'{package.name} may depend on {", ".join(below) or "no first-party package"} only, '
                                f'but depends on {dep}: {why}')
    return problems


def _explain(packages: dict[str, Package], path: list[str]) -> str:
    # CycleError lists the cycle with each package followed by one it is needed by.
    steps = [f'{b} -> {a}: {packages[b].needed.get(a, "declared in package.xml")}' for a, b in itertools.pairwise(path)]
    return ' -> '.join(reversed(path)) + '\n  ' + '\n  '.join(reversed(steps))


def test_the_ament_index_is_on_the_path() -> None:
    assert 'rclpy' in get_packages_with_prefixes(), 'no ROS packages on AMENT_PREFIX_PATH: source scripts/env.sh'


def test_every_package_xml_declares_what_its_package_imports_or_starts() -> None:
    packages, unknown = analyse(SRC, Resolver(_first_party(SRC)))
    assert set(packages) >= {'lfo_msgs_py', 'lfo_vision', 'lfo_primitives_ros', 'lfo_sim_bridge', 'lfo_bringup'}
    problems = unknown + declaration_problems(packages)
    assert not problems, '\n'.join(problems)


def test_first_party_packages_depend_on_each_other_one_way() -> None:
    packages, _ = analyse(SRC, Resolver(_first_party(SRC)))
    found = cycle(packages)
    assert not found, 'cycle among the packages: ' + _explain(packages, found)
    problems = layering_problems(packages, LAYERS)
    assert not problems, '\n'.join(problems)


def _package(src: Path, name: str, depends: list[str], files: dict[str, str]) -> None:
    tags = ''.join(f'<exec_depend>{dep}</exec_depend>' for dep in depends)
    (src / name).mkdir(parents=True)
    (src / name / 'package.xml').write_text(f'<package format="3"><name>{name}</name>{tags}</package>')
    for relative, text in files.items():
        (src / name / relative).parent.mkdir(parents=True, exist_ok=True)
        (src / name / relative).write_text(text)


def test_the_check_finds_undeclared_imports_and_started_packages_unused_depends_and_cycles(tmp_path: Path) -> None:
    cell = yaml.safe_dump({'cell': 'c', 'nodes': [{'name': 'n', 'package': 'low', 'executable': 'x'}]})
    low = 'import os\n\ndef f():\n    from high.tool import g\n\nT = "std_srvs/srv/Trigger"\n'
    _package(tmp_path, 'low', ['rclpy'], {'low/core.py': low})
    _package(tmp_path, 'high', ['python3-yaml', 'python3-numpy'],
             {'high/tool.py': 'import yaml\nimport rosbags\n', 'config/cells/c.yaml': cell,
              'launch/c.launch.py': 'Node(package="std_msgs", executable="e")\n', 'setup.py': 'import setuptools\n'})
    packages, unknown = analyse(tmp_path, Resolver(['low', 'high']))

    assert unknown == []
    assert declaration_problems(packages) == [
        "high: starts its nodes (config/cells/c.yaml (node 'n')) but package.xml has no <exec_depend>low</exec_depend>",
        'high: starts its nodes (launch/c.launch.py:1) but package.xml has no <exec_depend>std_msgs</exec_depend>',
        'high: package.xml declares python3-numpy, which nothing in the package imports or starts',
        'low: imports high (low/core.py:4) but package.xml has no <exec_depend>high</exec_depend>',
        'low: names std_srvs/srv/Trigger (low/core.py:6) but package.xml has no <exec_depend>std_srvs</exec_depend>',
        'low: package.xml declares rclpy, which nothing in the package imports or starts',
    ]
    assert sorted(cycle(packages)) == ['high', 'high', 'low']
    assert layering_problems(packages, (('low',), ('high',))) == [
        'low may depend on no first-party package only, but depends on high: imports high (low/core.py:4)']
    assert layering_problems(packages, (('high',),)) == [
        'low: in no layer of LAYERS; place it there',
        "high may depend on no first-party package only, but depends on low: starts its nodes (config/cells/c.yaml (node 'n'))"]
    _, unknown = analyse(tmp_path, Resolver(['low']))
    assert len(unknown) == 1 and "module 'high' is neither first-party" in unknown[0]
