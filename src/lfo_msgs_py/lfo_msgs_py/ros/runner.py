"""The main loop every node of the graph shares: init, spin, clean exit on SIGINT and SIGTERM.

A node that cannot start because of its configuration exits with code 2 after one log line that
names the parameter, which is what `cell` and launch files report; a node stopped by a signal
exits with 0 after destroying its publishers, so a supervisor can tell a crash from a stop.
"""

from __future__ import annotations

import sys
from collections.abc import Callable, Sequence

import rclpy
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node

from lfo_msgs_py.ros.params import ParameterError

__all__ = ['EXIT_BAD_CONFIG', 'run_node']

EXIT_BAD_CONFIG = 2


def run_node(factory: Callable[[], Node], *, name: str, args: Sequence[str] | None = None) -> int:
    """Create the node with ``factory`` and spin it until shutdown; return the exit code.

    The single-threaded executor is used on purpose: on two cores the multi-threaded one starves
    60 Hz timers, and the events executor does not return on SIGINT in this rclpy.
    """
    rclpy.init(args=list(sys.argv if args is None else args))
    try:
        try:
            node = factory()
        except ParameterError as error:
            rclpy.logging.get_logger(name).fatal(f'cannot start: {error}')
            return EXIT_BAD_CONFIG
        executor = SingleThreadedExecutor()
        executor.add_node(node)
        try:
            executor.spin()
        except (KeyboardInterrupt, ExternalShutdownException):
            pass
        except Exception:
            # A signal shuts the context down from rclpy's handler; if that lands while the
            # executor builds its wait set, rcl reports an invalid context. That is a stop, not
            # a crash; any error while the context is still valid is a real one.
            if rclpy.ok():
                raise
        finally:
            executor.remove_node(node)
            node.destroy_node()
        return 0
    finally:
        rclpy.try_shutdown()
