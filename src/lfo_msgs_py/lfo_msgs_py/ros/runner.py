"""The main loop every node of the graph shares: init, spin, orderly exit on SIGINT and SIGTERM.

A node that cannot start because of its configuration exits with code 2 after one log line that
names the parameter, which is what `cell` and launch files report; a node stopped by a signal
exits with 0, so a supervisor can tell a crash from a stop.

rclpy's own signal handler shuts the context down at once, while a node's worker threads (a serial
link, a simulation loop) may still be publishing. Here a signal only asks the loop to end; the node
is then destroyed (stopping its threads) while the context is still valid, and only then is the
context shut down.
"""

from __future__ import annotations

import gc
import signal
import sys
import threading
from collections.abc import Callable, Sequence

import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.experimental import EventsExecutor
from rclpy.node import Node
from rclpy.signals import SignalHandlerOptions

from lfo_msgs_py.memory import keep_freed_buffers
from lfo_msgs_py.ros.params import ParameterError

__all__ = ['EXIT_BAD_CONFIG', 'run_node']

EXIT_BAD_CONFIG = 2
_POLL_S = 0.1


def run_node(factory: Callable[[], Node | Sequence[Node]], *, name: str, args: Sequence[str] | None = None) -> int:
    """Create the node (or nodes) with ``factory`` and spin until SIGINT or SIGTERM; return the exit code.

    Several nodes in one process share one executor: on two cores every process of the graph
    costs a few per cent of a core for its DDS participant alone.

    The events executor (rclpy's C++ one) is used on purpose: the single-threaded executor rebuilds
    its wait set in Python for every callback it runs, which on two cores made it the largest part
    of a camera frame's way to a tilt command (a process with five controller nodes takes ten
    messages a frame) and, on a busy machine, let a tracker fall behind its camera; the
    multi-threaded one starves 60 Hz timers there. Its ``spin()`` never returns on a signal in this
    rclpy, hence the loop of short ``spin_once`` calls.
    """
    keep_freed_buffers()  # a camera image's buffers, allocated and freed at 60 Hz: see lfo_msgs_py.memory
    stop = threading.Event()
    previous = {s: signal.signal(s, lambda *_: stop.set()) for s in (signal.SIGINT, signal.SIGTERM)}
    rclpy.init(args=list(sys.argv if args is None else args), signal_handler_options=SignalHandlerOptions.NO)
    try:
        try:
            made = factory()
        except ParameterError as error:
            rclpy.logging.get_logger(name).fatal(f'cannot start: {error}')
            return EXIT_BAD_CONFIG
        nodes = [made] if isinstance(made, Node) else list(made)
        # What start-up made (modules, type support, a database, a layout) lives as long as the process: out of
        # the collector's way, a full collection scans only what came since, not pausing a 60 Hz callback for it.
        gc.freeze()
        executor = EventsExecutor()
        for node in nodes:
            executor.add_node(node)
        try:
            # A node with a job that ends (bag_play) sets ``finished`` (and ``exit_code``) to stop.
            while not stop.is_set() and not any(getattr(node, 'finished', False) for node in nodes):
                executor.spin_once(timeout_sec=_POLL_S)
        except (KeyboardInterrupt, ExternalShutdownException):
            pass
        finally:
            for node in nodes:
                executor.remove_node(node)
                node.destroy_node()
        return max(getattr(node, 'exit_code', 0) for node in nodes)
    finally:
        rclpy.try_shutdown()
        for signum, handler in previous.items():
            signal.signal(signum, handler)
