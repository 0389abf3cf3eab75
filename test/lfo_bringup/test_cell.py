"""The `cell` supervisor with real node processes: start, stop, required nodes, respawn, escalation."""

from __future__ import annotations

import os
import re
import signal
import time
from pathlib import Path

import pytest
import yaml

from lfo_msgs_py.topics import CLOCK
from support.ros_graph import GraphProbe, ProcessRunner, RunningProcess, executable

pytestmark = pytest.mark.integration
CELL = executable('lfo_bringup', 'cell')


def _cell_file(tmp_path: Path, *nodes: dict) -> str:
    path = tmp_path / 'cells' / 'lab.yaml'
    path.parent.mkdir(exist_ok=True)
    path.write_text(yaml.safe_dump({'cell': 'lab', 'nodes': list(nodes)}))
    return str(path)


def _pids(cell: RunningProcess, node: str) -> list[int]:
    return [int(pid) for pid in re.findall(rf"started '{node}' \(pid (\d+)\)", cell.output())]


def _alive(pid: int) -> bool:
    try:
        state = Path(f'/proc/{pid}/stat').read_text().split(') ', 1)[1][0]
    except (OSError, IndexError):
        return False
    return state != 'Z'


CLOCK_NODE = {'name': 'clock', 'package': 'lfo_sim_bridge', 'executable': 'sim_clock'}


def test_a_cell_runs_and_stops_on_sigterm(processes: ProcessRunner, probe: GraphProbe, tmp_path: Path) -> None:
    path = _cell_file(tmp_path, {**CLOCK_NODE, 'name': 'sim_clock', 'required': True})
    cell = processes.start([CELL, path, '--config-dir', tmp_path], name='cell')
    cell.wait_for_output("started 'sim_clock'")
    probe.collect(CLOCK, count=3)  # seen from another process
    cell.signal(signal.SIGTERM)
    assert cell.wait(20) == 0
    output = cell.output()
    assert 'received SIGTERM, stopping the cell' in output
    assert re.search(r'\[cell\] sim_clock\s+1\s+\d+\s+0$', output, re.MULTILINE), output
    assert '[sim_clock] [INFO]' in output  # the node's own log lines, prefixed with its name
    assert processes.surviving_pids() == []


def test_a_required_node_that_exits_stops_the_cell(processes: ProcessRunner, tmp_path: Path) -> None:
    path = _cell_file(tmp_path, {**CLOCK_NODE, 'required': True, 'parameters': {'rate_hz': 5000.0}},
                      {**CLOCK_NODE, 'name': 'bystander'})
    code, output = processes.run([CELL, path, '--config-dir', tmp_path], name='cell')
    assert code == 1
    assert "required node 'clock' exited with code 2; stopping the cell" in output
    assert "[clock] [FATAL]" in output and "parameter 'rate_hz'" in output
    assert processes.surviving_pids() == []


def test_a_respawned_node_comes_back_after_it_is_killed(processes: ProcessRunner, probe: GraphProbe, tmp_path: Path) -> None:
    path = _cell_file(tmp_path, {**CLOCK_NODE, 'respawn': True, 'respawn_delay': 0.2})
    cell = processes.start([CELL, path, '--config-dir', tmp_path], name='cell')
    cell.wait_for_output("started 'clock'")
    [first] = _pids(cell, 'clock')
    os.kill(first, signal.SIGKILL)
    cell.wait_for_output('respawning in 0.2 s')
    deadline = time.monotonic() + 10
    while len(_pids(cell, 'clock')) < 2 and time.monotonic() < deadline:
        time.sleep(0.05)
    assert len(_pids(cell, 'clock')) == 2, cell.output()
    probe.collect(CLOCK)  # the new process publishes again
    cell.signal(signal.SIGINT)
    assert cell.wait(20) == 0
    assert re.search(r'\[cell\] clock\s+2\s+\d+\s+0$', cell.output(), re.MULTILINE), cell.output()
    assert not any(_alive(pid) for pid in _pids(cell, 'clock'))


@pytest.fixture
def stubborn_package(tmp_path: Path) -> Path:
    """An ament prefix holding a package whose one executable ignores SIGINT and SIGTERM."""
    prefix = tmp_path / 'prefix'
    (prefix / 'share' / 'ament_index' / 'resource_index' / 'packages').mkdir(parents=True)
    (prefix / 'share' / 'ament_index' / 'resource_index' / 'packages' / 'stubborn_pkg').touch()
    script = prefix / 'lib' / 'stubborn_pkg' / 'stubborn'
    script.parent.mkdir(parents=True)
    script.write_text("#!/bin/bash\ntrap '' INT TERM\necho ready\nwhile true; do sleep 0.1; done\n")
    script.chmod(0o755)
    return prefix


def test_a_node_that_ignores_sigint_is_terminated_then_killed(
    processes: ProcessRunner, tmp_path: Path, stubborn_package: Path
) -> None:
    path = _cell_file(tmp_path, {'name': 'stubborn', 'package': 'stubborn_pkg', 'executable': 'stubborn'})
    env = {'AMENT_PREFIX_PATH': f"{stubborn_package}:{os.environ['AMENT_PREFIX_PATH']}"}
    cell = processes.start([CELL, path, '--config-dir', tmp_path, '--stop-timeout', '0.5'], name='cell', env=env)
    cell.wait_for_output('[stubborn] ready')
    [pid] = _pids(cell, 'stubborn')
    cell.signal(signal.SIGINT)
    cell.wait(20)
    output = cell.output()
    assert 'stubborn still running; sending SIGTERM' in output
    assert 'stubborn still running; sending SIGKILL' in output
    assert not _alive(pid)
    assert processes.surviving_pids() == []


@pytest.mark.parametrize(
    ('node', 'reason'),
    [
        ({**CLOCK_NODE, 'executable': 'no_such_node'}, "package 'lfo_sim_bridge' has no executable 'no_such_node'"),
        ({**CLOCK_NODE, 'package': 'no_such_pkg'}, "package 'no_such_pkg' is not installed"),
        ({**CLOCK_NODE, 'respwan': True}, 'unknown key(s) respwan'),
    ],
)
def test_a_bad_description_starts_nothing(processes: ProcessRunner, tmp_path: Path, node: dict, reason: str) -> None:
    code, output = processes.run([CELL, _cell_file(tmp_path, node), '--config-dir', tmp_path], name='cell')
    assert code == 2
    assert reason in output
    assert 'started' not in output


def test_dry_run_prints_what_ros2_run_would_start(processes: ProcessRunner) -> None:
    code, output = processes.run([CELL, 'maze_sim', '--dry-run'], name='cell')
    assert code == 0
    sim, line, tracker, scene, referee = output.splitlines()
    assert sim.split()[0].endswith('/lib/lfo_sim_bridge/maze_sim')
    assert line.split()[0].endswith('/lib/lfo_primitives_ros/maze_driver')
    assert tracker.split()[0].endswith('/lib/lfo_vision/blob_tracker')
    assert scene.split()[0].endswith('/lib/lfo_primitives_ros/scene_markers')
    assert referee.split()[0].endswith('/lib/lfo_primitives_ros/referee')
    assert '--ros-args -r __node:=maze_driver --params-file ' in line
    assert '/config/maze/cell.yaml --params-file ' in line
    overrides = Path(line.split()[-1])
    assert overrides.name == 'maze_driver.overrides.yaml'
    assert yaml.safe_load(overrides.read_text()) == {'maze_driver': {'ros__parameters': {'use_sim_time': True}}}


def test_a_params_file_for_every_node_plays_a_cell_in_another_setting(processes: ProcessRunner) -> None:
    """The narrow maze in the simulated cell: every node is given maze/narrow.yaml after its own files."""
    code, output = processes.run([CELL, 'maze_sim', '--dry-run', '--params-file', 'maze/narrow.yaml'], name='cell')
    assert code == 0
    for line in output.splitlines():
        files = line.split('--params-file ')[1:]
        assert files[-2].strip().endswith('/config/maze/narrow.yaml'), line  # then the node's overrides
    code, output = processes.run([CELL, 'maze_sim', '--dry-run', '--params-file', 'maze/wide.yaml'], name='cell')
    assert code == 2 and "--params-file 'maze/wide.yaml' does not exist" in output
