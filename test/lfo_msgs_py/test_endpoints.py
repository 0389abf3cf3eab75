"""Endpoints from a topic's definition: a subscriber that keeps a deeper history loses nothing while held up."""

from __future__ import annotations

from collections.abc import Iterator

import pytest
import rclpy
from nav_msgs.msg import Odometry
from rclpy.duration import Duration
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.signals import SignalHandlerOptions

from lfo_msgs_py import topics
from lfo_msgs_py.ros.endpoints import publisher, subscription

TOPIC = topics.vision_topic('marble')  # reliable, 10 deep
SENT = 200


@pytest.fixture
def node() -> Iterator[Node]:
    context = rclpy.Context()
    rclpy.init(context=context, signal_handler_options=SignalHandlerOptions.NO)
    made = Node('endpoints_test', context=context)
    yield made
    made.destroy_node()
    context.try_shutdown()


def _received_while_held_up(node: Node, depth: int | None) -> int:
    """Publish ``SENT`` messages while the subscriber's executor is not spinning, then take in what it kept."""
    received: list[Odometry] = []
    subscription(node, TOPIC, received.append, depth=depth)
    pub = publisher(node, TOPIC)
    executor = SingleThreadedExecutor(context=node.context)
    executor.add_node(node)
    for _ in range(500):  # discovery
        if pub.get_subscription_count():
            break
        executor.spin_once(timeout_sec=0.01)
    assert pub.get_subscription_count() == 1
    for i in range(SENT):
        pub.publish(Odometry(child_frame_id=str(i)))
    assert pub.wait_for_all_acked(Duration(seconds=10.0))
    while True:  # until a spin takes nothing more in
        before = len(received)
        executor.spin_once(timeout_sec=0.2)
        if len(received) == before:
            return before


def test_a_deeper_subscriber_keeps_every_message_sent_while_it_was_held_up(node: Node) -> None:
    assert _received_while_held_up(node, depth=1000) == SENT


def test_the_topics_own_depth_keeps_only_the_last_ones(node: Node) -> None:
    assert _received_while_held_up(node, depth=None) <= 20  # what the deeper history is for
