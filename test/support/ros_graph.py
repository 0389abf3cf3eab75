"""Running real executables of the graph in tests, isolated and always cleaned up.

Every test run claims a ROS domain of its own (a lock file per domain id, so parallel runs on one
machine never see each other's nodes) and limits discovery to localhost. Processes are started
with a marker in their environment; after each test every process still carrying the marker (a
node, or a grandchild orphaned by a killed supervisor) is killed, so no process survives a test.
"""

from __future__ import annotations

import contextlib
import fcntl
import os
import signal
import subprocess
import time
import uuid
from collections.abc import Callable, Iterator, Sequence
from pathlib import Path
from typing import IO, Any

REPO_ROOT = Path(__file__).resolve().parents[2]
INSTALL = REPO_ROOT / 'install'
DDS_PROFILE = REPO_ROOT / 'config' / 'dds' / 'fastdds_profile.xml'
_MARKER = 'LFO_TEST_PROCESS'
_DOMAIN_RANGE = range(30, 100)


@contextlib.contextmanager
def claim_domain_id() -> Iterator[int]:
    """Hold an unused ROS_DOMAIN_ID (30-99) for as long as the context lasts."""
    start = os.getpid() % len(_DOMAIN_RANGE)
    for offset in range(len(_DOMAIN_RANGE)):
        domain = _DOMAIN_RANGE[(start + offset) % len(_DOMAIN_RANGE)]
        lock = open(f'/tmp/lfo-ros-domain-{domain}.lock', 'w')
        try:
            fcntl.flock(lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            lock.close()
            continue
        try:
            yield domain
        finally:
            lock.close()
        return
    raise RuntimeError('every ROS domain id from 30 to 99 is held by another test run')


def executable(package: str, name: str) -> Path:
    """The installed executable, as ``ros2 run package name`` would start it."""
    path = INSTALL / package / 'lib' / package / name
    if not path.exists():
        raise FileNotFoundError(f'{path} is missing: run the tests with `make test`, which builds the workspace')
    return path


def _marked_pids(marker: str) -> list[int]:
    pids = []
    for entry in Path('/proc').iterdir():
        if not entry.name.isdigit():
            continue
        try:
            environ = (entry / 'environ').read_bytes()
        except OSError:
            continue
        if f'{_MARKER}={marker}'.encode() in environ.split(b'\0'):
            pids.append(int(entry.name))
    return pids


class RunningProcess:
    """A started executable whose combined output goes to a log file the test can read."""

    def __init__(self, popen: subprocess.Popen[bytes], log_path: Path, log_file: IO[bytes]) -> None:
        self.popen = popen
        self.log_path = log_path
        self._log_file = log_file

    @property
    def pid(self) -> int:
        return self.popen.pid

    def output(self) -> str:
        return self.log_path.read_text(errors='replace')

    def wait_for_output(self, text: str, timeout: float = 20.0) -> str:
        """Wait until ``text`` appears in the output; fail with the output so far if it does not."""
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            output = self.output()
            if text in output:
                return output
            if self.popen.poll() is not None:
                break
            time.sleep(0.05)
        raise AssertionError(f'{text!r} not seen within {timeout} s; output:\n{self.output()}')

    def wait(self, timeout: float = 30.0) -> int:
        return self.popen.wait(timeout)

    def signal(self, signum: int) -> None:
        self.popen.send_signal(signum)

    def close(self) -> None:
        self._log_file.close()


class ProcessRunner:
    """Starts executables for one test and stops every one of them (and their children) after it."""

    def __init__(self, *, env: dict[str, str], log_dir: Path) -> None:
        self._marker = uuid.uuid4().hex
        self.env = {**env, _MARKER: self._marker}
        self._log_dir = log_dir
        self._started: list[RunningProcess] = []

    def start(
        self,
        argv: Sequence[str | os.PathLike[str]],
        *,
        name: str,
        env: dict[str, str] | None = None,
        base_env: dict[str, str] | None = None,
    ) -> RunningProcess:
        """Start ``argv`` with the test's environment (or ``base_env``) updated by ``env``."""
        log_path = self._log_dir / f'{name}-{len(self._started)}.log'
        log_file = open(log_path, 'wb')
        popen = subprocess.Popen(
            [str(a) for a in argv],
            stdin=subprocess.DEVNULL,
            stdout=log_file,
            stderr=subprocess.STDOUT,
            env={**(self.env if base_env is None else base_env), **(env or {}), _MARKER: self._marker},
            start_new_session=True,
        )
        process = RunningProcess(popen, log_path, log_file)
        self._started.append(process)
        return process

    def run(self, argv: Sequence[str | os.PathLike[str]], *, name: str, timeout: float = 60.0) -> tuple[int, str]:
        """Start, wait for the exit, return (code, output)."""
        process = self.start(argv, name=name)
        return process.wait(timeout), process.output()

    def stop_all(self) -> None:
        for process in self._started:
            if process.popen.poll() is None:
                with contextlib.suppress(ProcessLookupError):
                    os.killpg(process.pid, signal.SIGINT)
        deadline = time.monotonic() + 10.0
        for process in self._started:
            with contextlib.suppress(subprocess.TimeoutExpired):
                process.popen.wait(max(0.0, deadline - time.monotonic()))
        for pid in _marked_pids(self._marker):
            with contextlib.suppress(ProcessLookupError):
                os.kill(pid, signal.SIGKILL)
        for process in self._started:
            if process.popen.poll() is None:
                process.popen.kill()
                process.popen.wait()
            process.close()

    def surviving_pids(self) -> list[int]:
        """Processes started by this runner, or by what it started, that are still alive."""
        return [pid for pid in _marked_pids(self._marker) if not _is_zombie(pid)]


def _is_zombie(pid: int) -> bool:
    try:
        return Path(f'/proc/{pid}/stat').read_text().split(') ', 1)[1].startswith('Z')
    except (OSError, IndexError):
        return True


class GraphProbe:
    """An in-test rclpy node on the test's domain, in a private context, to watch the graph."""

    def __init__(self) -> None:
        import rclpy
        from rclpy.executors import SingleThreadedExecutor
        from rclpy.signals import SignalHandlerOptions

        self._context = rclpy.Context()
        rclpy.init(context=self._context, signal_handler_options=SignalHandlerOptions.NO)
        self.node = rclpy.create_node('test_probe', context=self._context)
        self._executor = SingleThreadedExecutor(context=self._context)
        self._executor.add_node(self.node)

    def spin_until(self, done: Callable[[], bool], timeout: float) -> bool:
        deadline = time.monotonic() + timeout
        while not done():
            if time.monotonic() > deadline:
                return False
            self._executor.spin_once(timeout_sec=0.05)
        return True

    def collect(self, topic: Any, *, count: int = 1, timeout: float = 15.0, qos: Any = None) -> list[Any]:
        """The first ``count`` messages on ``topic`` (a TopicSpec), or fail after ``timeout``."""
        from lfo_msgs_py.ros.qos import qos_profile

        received: list[Any] = []
        subscription = self.node.create_subscription(
            topic.msg_class(), topic.name, received.append, qos or qos_profile(topic)
        )
        try:
            if not self.spin_until(lambda: len(received) >= count, timeout):
                raise AssertionError(f'{len(received)} of {count} messages on {topic.name} within {timeout} s')
            return received[:count]
        finally:
            self.node.destroy_subscription(subscription)

    def record(self, topic: Any, *, seconds: float) -> list[tuple[float, Any]]:
        """Every message on ``topic`` for ``seconds`` of wall time, with its monotonic arrival time."""
        from lfo_msgs_py.ros.qos import qos_profile

        received: list[tuple[float, Any]] = []
        subscription = self.node.create_subscription(
            topic.msg_class(), topic.name, lambda msg: received.append((time.monotonic(), msg)), qos_profile(topic)
        )
        try:
            self.spin_until(lambda: False, seconds)
            return received
        finally:
            self.node.destroy_subscription(subscription)

    def diagnostic(self, name: str, *, timeout: float = 10.0) -> dict[str, Any]:
        """The next status called ``name`` on /diagnostics, as {level, message, key: value...}.

        Several nodes publish on /diagnostics, so arrays are read until one holds that status.
        """
        from lfo_msgs_py.topics import DIAGNOSTICS

        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            for array in self.collect(DIAGNOSTICS, timeout=timeout):
                for status in array.status:
                    if status.name == name:
                        return {'level': status.level, 'message': status.message,
                                **{kv.key: kv.value for kv in status.values}}
        raise AssertionError(f'no {name!r} status on /diagnostics within {timeout} s')

    def close(self) -> None:
        self._executor.shutdown()
        self.node.destroy_node()
        self._context.try_shutdown()
