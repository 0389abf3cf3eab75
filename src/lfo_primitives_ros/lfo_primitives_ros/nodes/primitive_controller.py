"""``primitive_controller``: the action controller of one primitive kind (paper, section 3.2).

One node per kind (``kind:=roll_off_wall``); ``primitive_controllers`` runs one node for every
kind of the maze in a single process, named ``<kind>_controller``. The gating is task-generic; the
task (``task:=maze``, see :mod:`lfo_primitives_ros.nodes.tasks`) brings the controller itself and
the command topic. A controller commands (the maze: ``/maze/tilt_controller/commands``) only while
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
from lfo_msgs_py.values import ActivePrimitive, OutcomeResult, PrimitiveOutcome
from lfo_primitives_ros.nodes.tasks import TASKS, declare_task

_LIMIT_MARGIN_S = 0.5


class PrimitiveControllerNode(Node):
    def __init__(self, *, kind: str | None = None, process: ProcessArguments | None = None) -> None:
        if process is None:
            super().__init__('primitive_controller')
        else:
            super().__init__(f'{kind}_controller', cli_args=process.ros_args, use_global_arguments=False,
                             parameter_overrides=process.parameters)
        task = declare_task(self)
        config = {'task': self.get_parameter('task').value} | declare_parameters(self, (
            Param(name='kind', type=str, choices=task.kinds, default=kind,
                  description='The primitive this controller performs.'),
            *task.controller_params))
        self.kind = config['kind']
        self._controller = task.make_controller(self.kind, config)
        self._to_msg = task.command_to_msg
        self._active: ActivePrimitive | None = None
        self._running = False
        self._began_ns = 0
        self._reported: int | None = None
        """The last decision this controller reported on: it does not begin that one again."""
        self._commands = 0
        self._outcomes: deque[str] = deque(maxlen=5)
        self._command_pub = publisher(self, task.command_topic)
        self._status_pub = publisher(self, topics.PRIMITIVE_STATUS)
        envelope_subscription(self, topics.PRIMITIVE_ACTIVE, ActivePrimitive, self._on_active)
        self._observations = task.observe(self, self._on_observation, full_state=False)
        self._diagnostics = DiagnosticsPublisher(self, hardware_id=config['task'], tasks={self.kind: self._health})
        self.get_logger().info(f"{self.kind} controller ready ({config['task']})")

    def _on_active(self, active: ActivePrimitive) -> None:
        previous = self._active
        if previous is not None and active.sequence == previous.sequence:
            return
        self._active = active
        self._running = False
        if active.kind == self.kind:
            # Begin with the newest observation, or the next one if there is none yet.
            latest = self._observations.latest
            if latest is not None:
                self._begin(latest)

    def _begin(self, obs: Any) -> None:
        assert self._active is not None
        try:
            self._controller.begin(obs, self._active.sub_goal)
        except ValueError as error:
            self.get_logger().error(f'cannot perform decision {self._active.sequence}: {error}')
            self._report(self._active, OutcomeResult.FAILED, str(error))
            return
        self._began_ns = obs.stamp_ns
        self._running = True

    def _on_observation(self, obs: Any) -> None:
        active = self._active
        if active is None or active.kind != self.kind:
            return
        if not self._running:
            if self._reported == active.sequence:
                return
            self._begin(obs)
            if not self._running:
                return
        limit_s = active.time_limit_s
        if limit_s > 0 and (obs.stamp_ns - self._began_ns) / 1e9 > limit_s + _LIMIT_MARGIN_S:
            self._report(active, OutcomeResult.TIMED_OUT, 'time limit passed with no new decision')
            self._running = False
            return
        command, result, detail = self._controller.step(obs)
        self._command_pub.publish(self._to_msg(command))
        self._commands += 1
        if result is not None:
            self._report(active, result, detail)
            self._running = False

    def _report(self, active: ActivePrimitive, result: OutcomeResult, detail: str) -> None:
        self._status_pub.publish(codecs.envelope_to_msg(PrimitiveOutcome(
            stamp_ns=self.get_clock().now().nanoseconds, sequence=active.sequence, kind=active.kind,
            result=result, detail=detail)))
        self._outcomes.append(f'#{active.sequence} {result.value} ({detail})')
        self._reported = active.sequence

    def _health(self) -> Health:
        values = {'commands': self._commands, 'last_outcomes': '; '.join(self._outcomes) or '-',
                  'active': f'{self._active.kind or "idle"} #{self._active.sequence}' if self._active else 'none',
                  **{f'rejected {topic}': n for topic, n in self._observations.rejected.items()}}
        state = 'commanding' if self._running else 'quiet'
        return Health(level=Level.OK, message=state, values=values)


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


def main_all() -> None:
    process = ProcessArguments.parse(sys.argv)
    sys.exit(run_node(lambda: [PrimitiveControllerNode(kind=kind, process=process) for kind in TASKS['maze'].kinds],
                      name='primitive_controllers'))
