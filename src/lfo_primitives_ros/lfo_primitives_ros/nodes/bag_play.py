"""``bag_play``: replay a rosbag2 bag with its recorded timing, as ``ros2 bag play`` would.

    ros2 run lfo_primitives_ros bag_play --ros-args -p bag:=bags/maze/demo_1 -p rate:=4.0 -p publish_clock:=true

Messages are published raw, as recorded, paced by their recorded times divided by ``rate``;
``topics`` selects some (all when empty), ``start_offset_s`` skips the bag's beginning, and
``publish_clock`` publishes the bag's time on ``/clock`` for nodes under ``use_sim_time``. Playing
begins once every played topic has a subscriber, or after ``wait_for_subscribers_s`` with a warning
naming the topics that have none: a subscriber discovered later misses the bag's beginning. The bag
is checked whole before the first message is sent: a truncated, corrupt or foreign bag stops the
node at once with an error naming it (exit code 2). The node exits 0 when the bag is played.
"""

from __future__ import annotations

import importlib
import sys
import threading
import time

from rclpy.duration import Duration
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock

from lfo_msgs_py import codecs, topics
from lfo_msgs_py.ros.endpoints import publisher
from lfo_msgs_py.ros.params import Param, ParameterError, declare_parameters
from lfo_msgs_py.ros.qos import qos_profile, with_depth
from lfo_msgs_py.ros.runner import run_node
from lfo_primitives_ros.bags.store import BagError, open_bag, read_messages

PARAMS = (
    Param(name='bag', type=str, description='The bag folder to play.'),
    Param(name='rate', type=float, default=1.0, low=0.01, high=100.0, description='Playback speed factor.'),
    Param(name='topics', type=list[str], default=[''], description='Topics to play; empty plays all.'),
    Param(name='start_offset_s', type=float, default=0.0, low=0.0, high=1e6,
          description="Seconds of the bag's beginning to skip."),
    Param(name='publish_clock', type=bool, default=False, description="Publish the bag's time on /clock."),
    Param(name='wait_for_subscribers_s', type=float, default=2.0, low=0.0, high=600.0,
          description='At most how long (s) to wait for every played topic to have a subscriber before the first '
                      'message: a subscriber discovered later misses the bag\'s beginning.'),
)

PLAY_DEPTH = 1000
"""Messages a reliable topic's player keeps for a subscriber that has not acknowledged them: the topic's own depth (10:
0.1 s of the hockey paddle's 100 Hz) lets a subscriber whose process is not scheduled for that long lose what the
bag holds. Best-effort topics (the images) keep their depth: nothing is resent on them, and a thousand images would
take a gigabyte. Latched topics keep theirs too: a late subscriber is to get their last messages, not a thousand."""


def _play_qos(qos: QoSProfile) -> QoSProfile:
    if qos.reliability != ReliabilityPolicy.RELIABLE or qos.durability != DurabilityPolicy.VOLATILE:
        return qos
    return with_depth(qos, max(qos.depth, PLAY_DEPTH))


class BagPlayNode(Node):
    def __init__(self) -> None:
        super().__init__('bag_play')
        config = declare_parameters(self, PARAMS)
        selected = [t for t in config['topics'] if t]
        try:
            self._info = open_bag(config['bag'])
            self._messages = read_messages(self._info, topics=selected,
                                           start_offset_ns=round(config['start_offset_s'] * 1e9))
        except BagError as error:
            raise ParameterError(f"parameter 'bag': {error}") from None
        self._topic_pubs = {}
        for name, msg_type in self._info.topics.items():
            if selected and name not in selected:
                continue
            spec = topics.find_topic(name)
            package, _, message = msg_type.split('/')
            msg_class = getattr(importlib.import_module(f'{package}.msg'), message)
            self._topic_pubs[name] = self.create_publisher(msg_class, name, _play_qos(
                qos_profile(spec) if spec and spec.msg_type == msg_type else QoSProfile(depth=100)))
        self._clock = publisher(self, topics.CLOCK) if config['publish_clock'] else None
        self._rate = config['rate']
        self._wait_s = config['wait_for_subscribers_s']
        self.finished = False
        self.exit_code = 0
        self.played = 0
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._play, name='bag_play', daemon=True)
        self.get_logger().info(f"playing {self._info.path} ({self._info.message_count} messages, origin "
                               f"{self._info.custom_data.get('origin', 'unknown')}) at {self._rate:g}x")
        self._thread.start()

    def _play(self) -> None:
        try:
            self._replay()
        except BagError as error:  # the storage changed under us after it was checked
            self.get_logger().error(f'playback stopped: {error}')
            self.exit_code = 1
        finally:
            self.finished = True

    def _replay(self) -> None:
        # Let subscribers discover the publishers before the first message (up to wait_for_subscribers_s if none listens).
        deadline = time.monotonic() + self._wait_s
        while time.monotonic() < deadline and not all(p.get_subscription_count() for p in self._topic_pubs.values()):
            self._stop.wait(0.05)
        unheard = [name for name, pub in self._topic_pubs.items() if not pub.get_subscription_count()]
        if unheard:
            self.get_logger().warn(f'playing with no subscriber on {", ".join(unheard)} after {self._wait_s:g} s '
                                   '(wait_for_subscribers_s): one discovered later misses the bag\'s beginning')
        self._stop.wait(0.2)
        first_ns = wall_start = None
        for message in self._messages:
            if self._stop.is_set():
                return
            if first_ns is None:
                first_ns, wall_start = message.timestamp_ns, time.monotonic()
            due = wall_start + (message.timestamp_ns - first_ns) / 1e9 / self._rate
            self._stop.wait(max(0.0, due - time.monotonic()))
            if self._clock is not None:
                self._clock.publish(Clock(clock=codecs.stamp_to_msg(message.timestamp_ns)))
            self._topic_pubs[message.topic].publish(message.data)
            self.played += 1
        for pub in self._topic_pubs.values():  # the last messages reach reliable subscribers before we exit
            pub.wait_for_all_acked(Duration(seconds=2.0))
        self.get_logger().info(f'played {self.played} messages')

    def destroy_node(self) -> None:
        self._stop.set()
        self._thread.join(timeout=2.0)
        super().destroy_node()


def main() -> None:
    sys.exit(run_node(BagPlayNode, name='bag_play'))
