"""``bag_record``: record named topics to a rosbag2 mcap bag, as ``ros2 bag record`` would.

    ros2 run lfo_primitives_ros bag_record --ros-args -p output:=bags/maze/demo_4 -p origin:=person
    ros2 run lfo_primitives_ros bag_record --ros-args -p output:=/tmp/b -p topics:="['/vision/marble']"

By default it records what a demonstration of the ``task`` (default maze, see
:mod:`lfo_primitives_ros.bindings`) needs: what the recogniser is fed, the game events, what
the person did and the scene to draw it on (the maze: the marble, the board's joint states, the knobs,
the game events and ``/scene/markers``, the layout ``scene_markers`` publishes).

Messages are stored as they arrive (raw CDR, no conversion) with the node's clock as their time,
which is simulated time under ``use_sim_time``. Topics of the graph are subscribed with their own
QoS and a deep queue, so bursts are not lost; other topics are subscribed once discovered. A topic
is in the bag from when it is subscribed, so one that stayed silent is there with no messages.
The bag's metadata records ``origin`` and ``description``. The bag is finished on SIGINT/SIGTERM.
``compression:=zstd`` compresses the mcap's chunks (as ``ros2 bag record --storage-preset-profile
zstd_fast`` does; ``ros2 bag play`` reads it): numeric topics at 60-100 Hz shrink several times.
"""

from __future__ import annotations

import sys

from rclpy.node import Node
from rclpy.qos import QoSProfile, ReliabilityPolicy

from lfo_msgs_py import topics
from lfo_msgs_py.ros.params import Param, ParameterError, declare_parameters
from lfo_msgs_py.ros.qos import qos_profile
from lfo_msgs_py.ros.runner import run_node
from lfo_primitives_ros.bags.store import COMPRESSIONS, BagError, BagRecorder
from lfo_primitives_ros.bindings import TaskBinding, declare_task


def _params(task: TaskBinding) -> tuple[Param, ...]:
    return (
        Param(name='output', type=str, description='Folder of the new bag (must not exist).'),
        Param(name='topics', type=list[str], default=list(task.demonstration_topics),
              description=f'Topics to record; by default what a demonstration of the {task.name} task needs.'),
        Param(name='origin', type=str, default='unknown',
              description="Who produced what the bag holds ('person', 'scripted demonstrator (simulation)', ...)."),
        Param(name='description', type=str, default='', description='Free text stored in the metadata.'),
        Param(name='compression', type=str, default='none', choices=COMPRESSIONS,
              description="'zstd': compress the mcap's chunks (every mcap reader, ros2 bag play too, reads them)."),
    )


_DEPTH = 1000


class BagRecordNode(Node):
    def __init__(self) -> None:
        super().__init__('bag_record')
        config = declare_parameters(self, _params(declare_task(self)))
        if not config['topics']:
            raise ParameterError("parameter 'topics': name at least one topic to record")
        try:
            self._recorder = BagRecorder(config['output'], compression=config['compression'],
                                         custom_data={'origin': config['origin'], 'description': config['description']})
        except BagError as error:
            raise ParameterError(f"parameter 'output': {error}") from None
        self._pending = set(config['topics'])
        self._subscriptions_by_topic: dict[str, object] = {}
        self._subscribe_known()
        self.create_timer(0.5, self._subscribe_discovered)
        self.get_logger().info(f"recording {', '.join(config['topics'])} to {config['output']}")

    def _subscribe(self, name: str, msg_type: str, qos: QoSProfile) -> None:
        package, _, message = msg_type.split('/')
        msg_class = getattr(__import__(f'{package}.msg', fromlist=[message]), message)
        self._recorder.add_topic(name, msg_type)
        self._subscriptions_by_topic[name] = self.create_subscription(
            msg_class, name, lambda data, n=name, t=msg_type: self._record(n, t, data), qos, raw=True)
        self._pending.discard(name)

    def _subscribe_known(self) -> None:
        for name in sorted(self._pending):
            spec = topics.find_topic(name)
            if spec is not None:
                profile = qos_profile(spec)
                self._subscribe(name, spec.msg_type, QoSProfile(
                    history=profile.history, depth=_DEPTH, reliability=profile.reliability, durability=profile.durability))

    def _subscribe_discovered(self) -> None:
        if not self._pending:
            return
        for name, types in self.get_topic_names_and_types():
            if name in self._pending and types:
                self._subscribe(name, types[0], QoSProfile(depth=_DEPTH, reliability=ReliabilityPolicy.BEST_EFFORT))
                self.get_logger().info(f'recording {name} ({types[0]}), discovered')

    def _record(self, topic: str, msg_type: str, data: bytes) -> None:
        self._recorder.write(topic, msg_type, self.get_clock().now().nanoseconds, data)

    def destroy_node(self) -> None:
        self._recorder.close()
        self.get_logger().info(f'bag {self._recorder.path} closed: {self._recorder.count} messages')
        super().destroy_node()


def main() -> None:
    sys.exit(run_node(BagRecordNode, name='bag_record'))
