"""Fixtures for every test: one isolated ROS domain per run, real processes, a graph probe."""

from __future__ import annotations

import contextlib
import os
from collections.abc import Iterator
from pathlib import Path

import pytest

from support.ros_graph import DDS_PROFILE, GraphProbe, ProcessRunner, claim_domain_id

_domain = contextlib.ExitStack()


def pytest_configure(config: pytest.Config) -> None:
    # Before any rclpy.init in this process, so the probe and every started node share the domain.
    domain = _domain.enter_context(claim_domain_id())
    os.environ['ROS_DOMAIN_ID'] = str(domain)
    os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    os.environ.setdefault('FASTRTPS_DEFAULT_PROFILES_FILE', str(DDS_PROFILE))
    os.environ['PYTHONUNBUFFERED'] = '1'


def pytest_unconfigure(config: pytest.Config) -> None:
    _domain.close()


def pytest_report_header(config: pytest.Config) -> str:
    return f"ROS_DOMAIN_ID={os.environ.get('ROS_DOMAIN_ID')} (localhost discovery)"


@pytest.fixture
def processes(tmp_path: Path) -> Iterator[ProcessRunner]:
    """Start executables as separate processes; all of them, and their children, stop after the test."""
    runner = ProcessRunner(env=dict(os.environ), log_dir=tmp_path)
    yield runner
    runner.stop_all()


@pytest.fixture
def probe() -> Iterator[GraphProbe]:
    graph_probe = GraphProbe()
    yield graph_probe
    graph_probe.close()
