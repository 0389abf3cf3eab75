"""Running real executables of the graph in tests, isolated and always cleaned up.

Every :class:`ProcessRunner` (one per test, or per module for a module-wide cell) claims a ROS
domain of its own (a lock file per domain id, so no other runner on this machine, of this run or
of a parallel one, shares it) and limits discovery to localhost; a :class:`GraphProbe` joins the
runner's domain. Nothing a test starts can therefore reach another test's graph, whatever it
publishes and however long it lingers. Processes are started with a marker in their environment;
when the runner closes, it stops every process still carrying the marker (a node, or a grandchild
orphaned by a killed supervisor) and waits until each one is gone, not merely signalled, before
the domain is given back; a process that needed SIGKILL fails the test, naming it.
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
from types import TracebackType
from typing import IO, Any

REPO_ROOT = Path(__file__).resolve().parents[2]
INSTALL = REPO_ROOT / 'install'
DDS_PROFILE = REPO_ROOT / 'config' / 'dds' / 'fastdds_profile.xml'
_MARKER = 'LFO_TEST_PROCESS'
_DOMAIN_RANGE = range(30, 100)
STOP_GRACE_S = 20.0
"""How long the processes of a test may take to exit after SIGINT (a cell stops its nodes one by one)."""


def _domain_lock(domain: int) -> Path:
    return Path(f'/tmp/lfo-ros-domain-{domain}.lock')


def _last_held(domain: int) -> float:
    try:
        return _domain_lock(domain).stat().st_mtime
    except FileNotFoundError:
        return 0.0


def try_lock(path: Path) -> IO[str] | None:
    """The lock file at ``path``, held exclusively until the returned file is closed; None if another holder on
    this machine (this test run or a parallel one) has it. Opened to append: trying a held lock leaves its time."""
    lock = open(path, 'a')
    try:
        fcntl.flock(lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        lock.close()
        return None
    return lock


@contextlib.contextmanager
def claim_domain_id() -> Iterator[int]:
    """Hold a ROS_DOMAIN_ID (30-99) that no other holder on this machine has, for as long as the context lasts.

    Of the free ids the one given back longest ago is taken, so a test never inherits the domain
    that the previous one has just left.
    """
    for domain in sorted(_DOMAIN_RANGE, key=_last_held):
        lock = try_lock(_domain_lock(domain))
        if lock is None:
            continue
        try:
            os.utime(lock.fileno())
            yield domain
        finally:
            os.utime(lock.fileno())  # given back now: the least recently held again only after the others
            lock.close()
        return
    raise RuntimeError(f'every ROS domain id from {_DOMAIN_RANGE.start} to {_DOMAIN_RANGE.stop - 1} is held')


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
        """Its exit code; a process still running after ``timeout`` fails the test with the end of its output."""
        try:
            return self.popen.wait(timeout)
        except subprocess.TimeoutExpired:
            raise AssertionError(f'still running after {timeout:g} s; the end of its output:\n{self.output()[-4000:]}') from None

    def failed(self) -> bool:
        """It has exited with an error: a test waiting for what it would have published can stop waiting."""
        return self.popen.poll() not in (None, 0)

    def signal(self, signum: int) -> None:
        self.popen.send_signal(signum)

    def close(self) -> None:
        self._log_file.close()


class LeftoverProcessError(AssertionError):
    """A process of a test outlived the time it had to stop: it was killed, and the test fails for it."""


class ProcessRunner:
    """Starts executables for one test on a ROS domain of its own; closing it stops them all, and waits until they are gone.

    Use it as a context manager (the ``processes`` fixture does). Every process gets the runner's
    ``ROS_DOMAIN_ID``; :attr:`domain_id` is what a :class:`GraphProbe` joins to see them.
    """

    def __init__(self, *, log_dir: Path, env: dict[str, str] | None = None) -> None:
        self._resources = contextlib.ExitStack()
        self.domain_id = self._resources.enter_context(claim_domain_id())
        self._marker = uuid.uuid4().hex
        self._isolation = {'ROS_DOMAIN_ID': str(self.domain_id), 'ROS_AUTOMATIC_DISCOVERY_RANGE': 'LOCALHOST',
                           _MARKER: self._marker}
        self.env = {**(os.environ if env is None else env), **self._isolation}
        self._log_dir = log_dir
        self._started: list[RunningProcess] = []

    def __enter__(self) -> ProcessRunner:
        return self

    def __exit__(self, kind: type[BaseException] | None, error: BaseException | None, trace: TracebackType | None) -> None:
        self.close()

    def start(
        self,
        argv: Sequence[str | os.PathLike[str]],
        *,
        name: str,
        env: dict[str, str] | None = None,
        base_env: dict[str, str] | None = None,
    ) -> RunningProcess:
        """Start ``argv`` with the test's environment (or ``base_env``) updated by ``env``; the domain is always the runner's."""
        log_path = self._log_dir / f'{name}-{len(self._started)}.log'
        log_file = open(log_path, 'wb')
        popen = subprocess.Popen(
            [str(a) for a in argv],
            stdin=subprocess.DEVNULL,
            stdout=log_file,
            stderr=subprocess.STDOUT,
            env={**(self.env if base_env is None else base_env), **(env or {}), **self._isolation},
            start_new_session=True,
        )
        process = RunningProcess(popen, log_path, log_file)
        self._started.append(process)
        return process

    def run(self, argv: Sequence[str | os.PathLike[str]], *, name: str, timeout: float = 60.0) -> tuple[int, str]:
        """Start, wait for the exit, return (code, output)."""
        process = self.start(argv, name=name)
        return process.wait(timeout), process.output()

    def log_tails(self, *, chars: int = 6000) -> list[tuple[str, str]]:
        """(log file name, its last ``chars``) of every process started: what a failed test's report shows."""
        return [(process.log_path.name, process.output()[-chars:]) for process in self._started]

    def surviving_pids(self) -> list[int]:
        """Processes started by this runner, or by what it started, that are still alive."""
        return [pid for pid in _marked_pids(self._marker) if not _is_zombie(pid)]

    def close(self) -> None:
        """SIGINT to what still runs, wait until every marked process is gone, then give the domain back.

        What has not exited ``STOP_GRACE_S`` after SIGINT is killed, and the test fails naming it:
        a node that does not stop when asked would otherwise go on publishing into whatever test
        comes next, or hold a device the next one needs.
        """
        try:
            for process in self._started:
                if process.popen.poll() is None:
                    with contextlib.suppress(ProcessLookupError):
                        os.killpg(process.pid, signal.SIGINT)
            self._wait_until_gone(STOP_GRACE_S)
            stubborn = {pid: _command_line(pid) for pid in self.surviving_pids()}
            for pid in stubborn:
                with contextlib.suppress(ProcessLookupError):
                    os.kill(pid, signal.SIGKILL)
            self._wait_until_gone(10.0)
            for process in self._started:
                with contextlib.suppress(subprocess.TimeoutExpired):
                    process.popen.wait(1.0)  # reaps it: it is gone by now, unless it survives SIGKILL
                process.close()
            survivors = {pid: _command_line(pid) for pid in self.surviving_pids()}
            if stubborn or survivors:
                lines = [f'  pid {pid}: {line}' for pid, line in stubborn.items()]
                raise LeftoverProcessError(
                    f'{len(stubborn)} process(es) did not stop within {STOP_GRACE_S:g} s of SIGINT and were killed'
                    + (f' ({len(survivors)} even survive SIGKILL)' if survivors else '')
                    + ':\n' + '\n'.join(lines) + f'\nlogs in {self._log_dir}')
        finally:
            self._resources.close()

    def _wait_until_gone(self, timeout: float) -> None:
        deadline = time.monotonic() + timeout
        while self.surviving_pids() and time.monotonic() < deadline:
            for process in self._started:
                process.popen.poll()  # reap our own children as they exit, so they do not linger as zombies
            time.sleep(0.05)


def _is_zombie(pid: int) -> bool:
    try:
        return Path(f'/proc/{pid}/stat').read_text().split(') ', 1)[1][0] in 'ZX'
    except (OSError, IndexError):
        return True


def _command_line(pid: int) -> str:
    try:
        return Path(f'/proc/{pid}/cmdline').read_bytes().replace(b'\0', b' ').decode(errors='replace').strip()
    except OSError:
        return '(gone)'


class GraphProbe:
    """An in-test rclpy node, in a private context on a runner's domain, to watch and drive that runner's graph."""

    def __init__(self, domain_id: int) -> None:
        import rclpy
        from rclpy.executors import SingleThreadedExecutor
        from rclpy.signals import SignalHandlerOptions

        self.domain_id = domain_id
        self._context = rclpy.Context()
        rclpy.init(context=self._context, domain_id=domain_id, signal_handler_options=SignalHandlerOptions.NO)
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

    def diagnostic(self, name: str, *, timeout: float = 60.0) -> dict[str, Any]:
        """The next status called ``name`` on /diagnostics, as {level, message, key: value...}.

        Several nodes publish on /diagnostics, so arrays are read until one holds that status, on one
        subscription for the whole wait (one made per array had to be discovered again each time: on a
        busy machine that took longer than the nodes' 1 Hz). ``timeout`` only bounds a status that never comes.
        """
        from lfo_msgs_py.ros.qos import qos_profile
        from lfo_msgs_py.topics import DIAGNOSTICS

        found: list[dict[str, Any]] = []

        def read(array: Any) -> None:
            found.extend({'level': status.level, 'message': status.message, **{kv.key: kv.value for kv in status.values}}
                         for status in array.status if status.name == name)

        subscription = self.node.create_subscription(DIAGNOSTICS.msg_class(), DIAGNOSTICS.name, read,
                                                     qos_profile(DIAGNOSTICS))
        try:
            if not self.spin_until(lambda: bool(found), timeout):
                raise AssertionError(f'no {name!r} status on /diagnostics within {timeout} s')
            return found[0]
        finally:
            self.node.destroy_subscription(subscription)

    def __enter__(self) -> GraphProbe:
        return self

    def __exit__(self, kind: type[BaseException] | None, error: BaseException | None, trace: TracebackType | None) -> None:
        self.close()

    def close(self) -> None:
        self._executor.shutdown()
        self.node.destroy_node()
        self._context.try_shutdown()
