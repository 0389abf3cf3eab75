"""``primitive_controller``: the action controller of one primitive kind (paper, section 3.2).

One node per kind (``kind:=roll_off_wall``); ``primitive_controllers`` runs one node for every
kind of its ``task`` in a single process, named ``<kind>_controller``. The gating is task-generic; the
task (``task:=maze``, see :mod:`lfo_primitives_ros.bindings`) brings the controller itself and
the command topic; the gating is :class:`~lfo_primitives_ros.framework.stepping.ControllerGate`, the same
the in-process games run. A controller commands (the maze: ``/maze/tilt_controller/commands``) only while
``/primitives/active`` names its kind, once per observation; at every other time it publishes
nothing, so exactly one controller drives the robot.
When its primitive ends (the observable event that completes it, or one that means it failed, or a
sub-goal it cannot use) it reports on ``/primitives/status`` and falls quiet until the selector
decides again. A primitive taken away by a newer decision is reported by the selector, which took
it; the controller just falls quiet. One that runs past its ``time_limit_s`` (by half a second:
the selector normally ends it first) is ended here too, so a controller never drives on alone
after the selector has gone.

    ros2 run lfo_primitives_ros primitive_controller --ros-args -p kind:=guide --params-file config/maze/agent.yaml
    ros2 run lfo_primitives_ros primitive_controllers --ros-args --params-file config/maze/agent.yaml

The maze's controllers never exceed ``max_tilt`` (below the driver's own limit, which the driver
enforces again). Commands are sent only in answer to an observation, so when vision loses the marble
the controller falls silent and the driver's command timeout holds the board.
"""

from __future__ import annotations

import sys
from collections import deque
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml
from rclpy.node import Node
from rclpy.parameter import Parameter

from lfo_msgs_py import codecs, topics
from lfo_msgs_py.paramfile import node_parameters
from lfo_msgs_py.ros.diagnostics import DiagnosticsPublisher, Health, Level
from lfo_msgs_py.ros.endpoints import envelope_subscription, publisher
from lfo_msgs_py.ros.params import Param, declare_parameters
from lfo_msgs_py.ros.runner import run_node
from lfo_msgs_py.values import ActivePrimitive, PrimitiveOutcome
from lfo_primitives_ros.bindings import Observations, declare_task
from lfo_primitives_ros.framework.stepping import CANNOT_BEGIN, ControllerGate


class PrimitiveControllerNode(Node):
    def __init__(self, *, kind: str | None = None, process: ProcessArguments | None = None,
                 observations: Observations | None = None) -> None:
        """``observations``: the process's one subscription, which passes every observation to :meth:`observe`."""
        if process is None:
            super().__init__('primitive_controller')
        else:
            super().__init__(f'{kind}_controller', cli_args=process.ros_args, use_global_arguments=False,
                             parameter_overrides=process.parameters)
        task = declare_task(self)
        config = {'task': task.name} | declare_parameters(self, (
            Param(name='kind', type=str, choices=task.kinds, default=kind,
                  description='The primitive this controller performs.'),
            *task.controller_params))
        self.kind = config['kind']
        self._gate = ControllerGate(task.make_controller(self.kind, config))
        self._described = dict(self._gate.controller.describe())
        self._to_msg = task.command_to_msg
        self._commands = 0
        self._outcomes: deque[str] = deque(maxlen=5)
        self._command_pub = publisher(self, task.command_topic)
        self._status_pub = publisher(self, topics.PRIMITIVE_STATUS)
        envelope_subscription(self, topics.PRIMITIVE_ACTIVE, ActivePrimitive, self._on_active)
        self._observations = task.observe(self, self.observe, False) if observations is None else observations
        self._diagnostics = DiagnosticsPublisher(self, hardware_id=task.name, tasks={self.kind: self._health})
        self.get_logger().info(f'{self.kind} controller ready ({task.name}; {_line(self._described)})')

    def _on_active(self, active: ActivePrimitive) -> None:
        failed = self._gate.on_decision(active, self._observations.latest)
        if failed is not None:
            self._report(failed)

    def observe(self, obs: Any) -> None:
        """Command for this observation if this controller's primitive is running; report how it ended."""
        command, outcome = self._gate.on_observation(obs)
        if command is not None:
            self._command_pub.publish(self._to_msg(command))
            self._commands += 1
        if outcome is not None:
            self._report(outcome)

    def _report(self, outcome: PrimitiveOutcome) -> None:
        if outcome.detail.startswith(CANNOT_BEGIN):
            self.get_logger().error(f'decision {outcome.sequence}: {outcome.detail}')
        self._status_pub.publish(codecs.envelope_to_msg(outcome))
        self._outcomes.append(f'#{outcome.sequence} {outcome.result.value} ({outcome.detail})')

    def _health(self) -> Health:
        active = self._gate.active
        described = dict(self._gate.controller.describe())
        if described != self._described:  # e.g. models relearnt from practice, taken up as a primitive began
            self._described = described
            self.get_logger().info(f'{self.kind} controller now acts on {_line(described)}')
        values = {'commands': self._commands, 'last_outcomes': '; '.join(self._outcomes) or '-',
                  'active': f'{active.kind or "idle"} #{active.sequence}' if active else 'none', **described,
                  **{f'rejected {topic}': n for topic, n in self._observations.rejected.items()}}
        state = 'commanding' if self._gate.running else 'quiet'
        return Health(level=Level.OK, message=state, values=values)


def _line(described: dict[str, str]) -> str:
    return '; '.join(f'{key}: {value}' for key, value in described.items())


def main() -> None:
    sys.exit(run_node(PrimitiveControllerNode, name='primitive_controller'))


@dataclass(frozen=True)
class ProcessArguments:
    """The process's ROS arguments shared out to the nodes it runs.

    A ``__node`` remapping would give every node of the process the same name, so it is left out;
    the parameters a parameter file gives that name (a cell's ``parameters:``, ``use_sim_time``)
    go to every node instead.
    """

    ros_args: list[str]
    parameters: list[Parameter]

    @classmethod
    def parse(cls, argv: Sequence[str]) -> ProcessArguments:
        ros = list(argv[argv.index('--ros-args') + 1:]) if '--ros-args' in argv else []
        kept, name, files, i = [], None, [], 0
        while i < len(ros):
            if ros[i] in ('-r', '--remap') and i + 1 < len(ros) and ros[i + 1].startswith('__node:='):
                name = ros[i + 1].split(':=', 1)[1]
                i += 2
                continue
            if ros[i] == '--params-file' and i + 1 < len(ros):
                files.append(ros[i + 1])
            kept.append(ros[i])
            i += 1
        values: dict[str, object] = {}
        for path in files if name else []:
            values.update(node_parameters(yaml.safe_load(Path(path).read_text()), name))
        return cls(ros_args=['--ros-args', *kept], parameters=[Parameter(k, value=v) for k, v in values.items()])


def _every_kind(process: ProcessArguments) -> list[Node]:
    """One controller node per kind of the process's ``task``, read the way every node reads it, and their observer.

    The observer, a node named as the process, holds the one subscription to the observations and
    passes each to every controller: rclpy takes and deserialises a message once per subscription
    (an Odometry about 60 us, and as much again to dispatch it), and with one per controller the
    active one's command waited on up to four others, 0.7 ms of the camera-to-command path.
    """
    observer = Node('primitive_controllers', cli_args=process.ros_args, use_global_arguments=False,
                    parameter_overrides=process.parameters)
    task = declare_task(observer)
    controllers: list[PrimitiveControllerNode] = []

    def each(obs: Any) -> None:
        for controller in controllers:
            controller.observe(obs)

    observations = task.observe(observer, each, False)
    controllers += [PrimitiveControllerNode(kind=kind, process=process, observations=observations)
                    for kind in task.kinds]
    return [observer, *controllers]


def main_all() -> None:
    process = ProcessArguments.parse(sys.argv)
    sys.exit(run_node(lambda: _every_kind(process), name='primitive_controllers'))
