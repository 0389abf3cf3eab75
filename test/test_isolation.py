"""The tests' isolation itself: each runner's graph on a domain of its own, and nothing outlives its test."""

from __future__ import annotations

from pathlib import Path

import pytest

from lfo_msgs_py.topics import CLOCK
from support import ros_graph
from support.ros_graph import GraphProbe, LeftoverProcessError, ProcessRunner, claim_domain_id, executable

pytestmark = pytest.mark.integration


def test_two_runners_never_see_each_others_nodes(tmp_path: Path) -> None:
    with ProcessRunner(log_dir=tmp_path) as first, ProcessRunner(log_dir=tmp_path) as second:
        assert first.domain_id != second.domain_id
        first.start([executable('lfo_sim_bridge', 'sim_clock')], name='sim_clock')
        with GraphProbe(first.domain_id) as beside, GraphProbe(second.domain_id) as elsewhere:
            beside.collect(CLOCK, count=3)
            elsewhere.spin_until(lambda: False, 2.0)  # discovery, had they been on one domain
            assert beside.node.count_publishers(CLOCK.name) == 1
            assert elsewhere.node.count_publishers(CLOCK.name) == 0


def test_a_process_that_does_not_stop_when_asked_fails_the_test_and_is_gone(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(ros_graph, 'STOP_GRACE_S', 1.0)
    runner = ProcessRunner(log_dir=tmp_path)
    stubborn = runner.start(['bash', '-c', "trap '' INT; echo ready; while true; do sleep 0.1; done"], name='stubborn')
    stubborn.wait_for_output('ready')
    with pytest.raises(LeftoverProcessError, match=r"did not stop within 1 s of SIGINT and were killed:\n  pid \d+: bash"):
        runner.close()
    assert stubborn.popen.poll() is not None
    assert runner.surviving_pids() == []  # its children too


def test_a_domain_given_back_is_not_the_next_one_taken() -> None:
    with claim_domain_id() as first:
        pass
    with claim_domain_id() as second:
        assert second != first
