"""Fixtures for every test: real processes on a ROS domain of their own per test, a graph probe on it."""

from __future__ import annotations

import contextlib
import os
from collections.abc import Iterator
from pathlib import Path

import pytest

from support.ros_graph import DDS_PROFILE, GraphProbe, ProcessRunner, claim_domain_id

_domain = contextlib.ExitStack()


def pytest_configure(config: pytest.Config) -> None:
    # Nodes a test creates in this process (not through a runner) get a domain no other run uses.
    domain = _domain.enter_context(claim_domain_id())
    os.environ['ROS_DOMAIN_ID'] = str(domain)
    os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    os.environ.setdefault('FASTRTPS_DEFAULT_PROFILES_FILE', str(DDS_PROFILE))
    os.environ['PYTHONUNBUFFERED'] = '1'


def pytest_unconfigure(config: pytest.Config) -> None:
    _domain.close()


def pytest_report_header(config: pytest.Config) -> str:
    return (f"ROS_DOMAIN_ID={os.environ.get('ROS_DOMAIN_ID')} in this process; each test's processes on a domain of "
            'their own (localhost discovery)')


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_makereport(item: pytest.Item, call: pytest.CallInfo[None]) -> Iterator[None]:
    """A failed test that started processes reports the end of each one's output: a rare failure is explained by
    its own run (the logs are in the test's tmp_path too, but pytest keeps only the last three runs' of those)."""
    outcome = yield
    report = outcome.get_result()
    runner = getattr(item, 'funcargs', {}).get('processes')
    if report.failed and report.when == 'call' and isinstance(runner, ProcessRunner):
        for name, text in runner.log_tails():
            report.sections.append((f'Captured output of {name}', text))


@pytest.fixture
def processes(tmp_path: Path) -> Iterator[ProcessRunner]:
    """Start executables as separate processes on the test's own ROS domain; after the test every one of them,
    and everything they started, is gone (or the test fails naming it)."""
    with ProcessRunner(log_dir=tmp_path) as runner:
        yield runner


@pytest.fixture
def probe(processes: ProcessRunner) -> Iterator[GraphProbe]:
    """A node in this process on the domain of the test's processes."""
    with GraphProbe(processes.domain_id) as graph_probe:
        yield graph_probe
