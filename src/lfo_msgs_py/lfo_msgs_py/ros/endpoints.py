"""Publishers and subscriptions made from a :class:`~lfo_msgs_py.topics.TopicSpec`.

So no node spells a topic's name, type or QoS itself: both ends of every topic get them from the
one definition, and a change there reaches every node.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from rclpy.node import Node
from rclpy.publisher import Publisher
from rclpy.subscription import Subscription

from lfo_msgs_py.ros.qos import qos_profile
from lfo_msgs_py.topics import TopicSpec

__all__ = ['publisher', 'subscription']


def publisher(node: Node, topic: TopicSpec) -> Publisher:
    return node.create_publisher(topic.msg_class(), topic.name, qos_profile(topic))


def subscription(node: Node, topic: TopicSpec, callback: Callable[[Any], None]) -> Subscription:
    return node.create_subscription(topic.msg_class(), topic.name, callback, qos_profile(topic))
