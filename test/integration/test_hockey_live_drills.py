"""The harness's shot drills through the live graph: scripts/hockey_live_drills.py, as a user runs it, on two drills.

A straight and a bank shot (seed 3, the simulator's exact models: both cross in process) are taken by the
real executables (hockey_sim's drill scene in synchronous time, arm_driver, blob_tracker,
primitive_controllers) with the script putting the puck down and handing over each decision; each must end
with a crossing of the person's end measured from ground truth, printed beside the in-process one. What
is counted is what the run reported, never how long it took.
"""

from __future__ import annotations

import csv
import math
import sys
from pathlib import Path

import pytest

from support.devices import free_udp_port
from support.ros_graph import REPO_ROOT, ProcessRunner

pytestmark = pytest.mark.integration
SCRIPT = REPO_ROOT / 'scripts' / 'hockey_live_drills.py'


@pytest.mark.timeout(600)
def test_two_drills_through_the_live_graph_each_cross_the_persons_end(processes: ProcessRunner, tmp_path: Path) -> None:
    table = tmp_path / 'drills.csv'
    run = processes.start([sys.executable, SCRIPT, '--drills', '1', '--seed', '3', '--models', 'exact',
                           '--domain', str(processes.domain_id), '--port', str(free_udp_port()), '--csv', table,
                           '--log', tmp_path / 'cell.log'], name='hockey_live_drills')
    code = run.wait(540)
    output = run.output()
    assert code == 0, output + (tmp_path / 'cell.log').read_text(errors='replace')[-3000:]
    rows = list(csv.DictReader(table.open()))
    assert [row['kind'] for row in rows] == ['straight_shot', 'bank_shot'], output
    for row in rows:
        assert row['live_outcome'] in ('goal', 'wide'), row  # it reached the person's end
        crossed = float(row['live_crossed_y'])
        assert abs(crossed) < 0.52 and math.isclose(float(row['live_error']), crossed - float(row['target_y'])), row
        assert row['kinematic_outcome'] in ('goal', 'wide'), row  # beside the same drill in process
        assert row['live_report'].startswith(('completed', 'failed', 'timed_out')), row  # the controller ran it
    assert '2 of 2 drills through the graph' in output
