"""Starting a cell's nodes as separate processes and watching over them, as ``ros2 launch`` would.

The supervisor resolves each node's executable exactly as ``ros2 run`` does, starts it with its
parameter files and remappings on the command line, prefixes every line it prints with the node's
name, restarts nodes marked ``respawn``, and stops the whole cell (non-zero exit) when a
``required`` node exits. On SIGINT or SIGTERM it asks each node to stop with SIGINT, as launch
does (last started first), then escalates to SIGTERM and SIGKILL after a timeout, so nothing is
left running.

Plain Python: it imports neither rclpy nor launch, so it runs wherever the install tree does.
"""

from __future__ import annotations

import os
import queue
import signal
import subprocess
import threading
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TextIO

from lfo_bringup.description import CellDescription, NodeDescription, write_overrides

__all__ = ['CellSupervisor', 'ExecutableNotFound', 'NodeProcess', 'find_executable', 'plan']

_POLL_S = 0.1


class ExecutableNotFound(LookupError):
    """A node whose package or executable is not installed."""


def find_executable(package: str, executable: str) -> Path:
    """``<prefix of package>/lib/<package>/<executable>``: what ``ros2 run`` starts."""
    from ament_index_python.packages import PackageNotFoundError, get_package_prefix

    try:
        prefix = Path(get_package_prefix(package))
    except PackageNotFoundError:
        raise ExecutableNotFound(f"package '{package}' is not installed (not on AMENT_PREFIX_PATH)") from None
    path = prefix / 'lib' / package / executable
    if not (path.is_file() and os.access(path, os.X_OK)):
        raise ExecutableNotFound(f"package '{package}' has no executable '{executable}' (looked for {path})")
    return path


@dataclass(frozen=True, kw_only=True)
class NodeProcess:
    """A node of the cell with the command line that starts it."""

    node: NodeDescription
    command: tuple[str, ...]

    def as_json(self) -> dict[str, object]:
        return {
            'name': self.node.name,
            'package': self.node.package,
            'executable': self.node.executable,
            'command': list(self.command),
            'params_files': [str(p) for p in self.node.params_files],
            'parameters': self.node.parameters,
            'remappings': [list(r) for r in self.node.remappings],
            'required': self.node.required,
            'respawn': self.node.respawn,
            'respawn_delay': self.node.respawn_delay_s,
            'nice': self.node.nice,
        }


def plan(cell: CellDescription, *, overrides_dir: Path) -> list[NodeProcess]:
    """The command line of every node; raises ExecutableNotFound before anything starts.

    Each node's ``parameters`` are written to a file in ``overrides_dir`` passed after its own.
    """
    processes = []
    for node in cell.nodes:
        # ``nice`` sets it before the node's exec, so every thread the node makes has it, as launch's prefix does.
        niceness = ['nice', '-n', str(node.nice)] if node.nice else []
        command = [*niceness, str(find_executable(node.package, node.executable)), '--ros-args', '-r', f'__node:={node.name}']
        for path in (*node.params_files, write_overrides(node, overrides_dir)):
            command += ['--params-file', str(path)]
        for old, new in node.remappings:
            command += ['-r', f'{old}:={new}']
        processes.append(NodeProcess(node=node, command=tuple(command)))
    return processes


@dataclass
class _Running:
    spec: NodeProcess
    process: subprocess.Popen[bytes] | None = None
    generation: int = 0
    starts: int = 0
    exit_code: int | None = None
    respawn_at: float | None = None
    pids: list[int] = field(default_factory=list)


class CellSupervisor:
    """Runs one cell until it is stopped, a required node exits, or every node has exited."""

    def __init__(
        self,
        *,
        processes: Sequence[NodeProcess],
        env: Mapping[str, str],
        out: TextIO,
        stop_timeout_s: float = 10.0,
    ) -> None:
        self._nodes = {p.node.name: _Running(spec=p) for p in processes}
        self._env = dict(env)
        self._out = out
        self._out_lock = threading.Lock()
        self._stop_timeout_s = stop_timeout_s
        self._exits: queue.Queue[tuple[str, int, int]] = queue.Queue()
        self._signal: int | None = None
        self._width = max(len(name) for name in self._nodes)

    def _print(self, source: str, line: str) -> None:
        with self._out_lock:
            self._out.write(f'[{source}] {line}\n')
            self._out.flush()

    def log(self, line: str) -> None:
        self._print('cell', line)

    def _pump(self, running: _Running, process: subprocess.Popen[bytes], generation: int) -> None:
        """Forward one process's output line by line, then report its exit."""
        assert process.stdout is not None
        for raw in process.stdout:
            self._print(running.spec.node.name, raw.decode(errors='replace').rstrip('\n'))
        self._exits.put((running.spec.node.name, generation, process.wait()))

    def _start(self, running: _Running) -> None:
        running.generation += 1
        running.starts += 1
        running.respawn_at = None
        running.exit_code = None
        try:
            # A process group of its own: a Ctrl-C in the terminal reaches only the supervisor,
            # which then stops the nodes in order instead of all of them racing at once.
            process = subprocess.Popen(
                running.spec.command,
                stdin=subprocess.DEVNULL,
                stdout=subprocess.PIPE,
                stderr=subprocess.STDOUT,
                env=self._env,
                process_group=0,
            )
        except OSError as error:
            self.log(f"cannot start '{running.spec.node.name}': {error}")
            self._exits.put((running.spec.node.name, running.generation, 127))
            return
        running.process = process
        running.pids.append(process.pid)
        # Where lowering it is not allowed, `nice` says so in the node's output and starts it at the parent's.
        nice = f', nice {running.spec.node.nice}' if running.spec.node.nice else ''
        self.log(f"started '{running.spec.node.name}' (pid {process.pid}{nice})")
        threading.Thread(target=self._pump, args=(running, process, running.generation), daemon=True).start()

    def _on_signal(self, signum: int, _frame: object) -> None:
        self._signal = signum

    def run(self, *, duration_s: float | None = None) -> int:
        """Start every node and supervise; the exit code is 0 for a clean stop, 1 otherwise."""
        previous = {s: signal.signal(s, self._on_signal) for s in (signal.SIGINT, signal.SIGTERM)}
        try:
            for running in self._nodes.values():
                self._start(running)
            code = self._supervise(duration_s)
        finally:
            self._stop_all()
            for signum, handler in previous.items():
                signal.signal(signum, handler)
        self._summary()
        return code

    def _supervise(self, duration_s: float | None) -> int:
        deadline = None if duration_s is None else time.monotonic() + duration_s
        while True:
            if self._signal is not None:
                self.log(f'received {signal.Signals(self._signal).name}, stopping the cell')
                return 0
            now = time.monotonic()
            if deadline is not None and now >= deadline:
                self.log(f'ran for {duration_s:g} s as asked, stopping the cell')
                return 0
            for running in self._nodes.values():
                if running.respawn_at is not None and now >= running.respawn_at:
                    self._start(running)
            try:
                name, generation, code = self._exits.get(timeout=_POLL_S)
            except queue.Empty:
                continue
            running = self._nodes[name]
            if generation != running.generation:
                continue
            running.process, running.exit_code = None, code
            node = running.spec.node
            if node.required:
                if code == 0:  # it finished its job (a simulator that played its games)
                    self.log(f"required node '{name}' finished; stopping the cell")
                    return 0
                self.log(f"required node '{name}' exited with code {code}; stopping the cell")
                return 1
            if node.respawn:
                self.log(f"node '{name}' exited with code {code}; respawning in {node.respawn_delay_s:g} s")
                running.respawn_at = time.monotonic() + node.respawn_delay_s
                continue
            self.log(f"node '{name}' exited with code {code}")
            if all(r.process is None and r.respawn_at is None for r in self._nodes.values()):
                self.log('every node has exited')
                return 0 if all(r.exit_code == 0 for r in self._nodes.values()) else 1

    def _stop_all(self) -> None:
        """Stop the nodes in reverse start order: SIGINT, then SIGTERM, then SIGKILL after timeouts.

        Reverse order lets a node stop before what it depends on (a driver before the simulated
        board it talks to), so shutting a cell down does not read as a fault in its logs.
        """
        for running in self._nodes.values():
            running.respawn_at = None
        for running in reversed(self._nodes.values()):
            process = running.process
            if process is None:
                continue
            for signum, timeout in ((signal.SIGINT, self._stop_timeout_s), (signal.SIGTERM, 2.0), (signal.SIGKILL, 2.0)):
                if process.poll() is not None:
                    break
                if signum != signal.SIGINT:
                    self.log(f'{running.spec.node.name} still running; sending {signum.name}')
                try:
                    os.killpg(process.pid, signum)
                except ProcessLookupError:
                    break
                try:
                    process.wait(timeout)
                except subprocess.TimeoutExpired:
                    pass
            running.exit_code = process.wait()
            running.process = None

    def _summary(self) -> None:
        self.log(f"{'node':<{self._width}}  starts  last pid  exit code")
        for name, running in self._nodes.items():
            pid = running.pids[-1] if running.pids else '-'
            code = '-' if running.exit_code is None else running.exit_code
            self.log(f'{name:<{self._width}}  {running.starts:>6}  {pid!s:>8}  {code!s:>9}')
