"""Publishers and subscriptions made from a :class:`~lfo_msgs_py.topics.TopicSpec`.

So no node spells a topic's name, type or QoS itself: both ends of every topic get them from the
one definition, and a change there reaches every node. :func:`envelope_subscription` also decodes
an envelope topic: a message that does not decode is logged (once per topic) and dropped, so a
node acts only on values it could check.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, TypeVar

from rclpy.node import Node
from rclpy.publisher import Publisher
from rclpy.subscription import Subscription
from std_msgs.msg import String

from lfo_msgs_py.codecs import EncodingError, envelope_from_msg
from lfo_msgs_py.envelope import Envelope
from lfo_msgs_py.ros.qos import qos_profile, with_depth
from lfo_msgs_py.topics import TopicSpec

__all__ = ['envelope_subscription', 'publisher', 'subscription']

E = TypeVar('E', bound=Envelope)


def publisher(node: Node, topic: TopicSpec) -> Publisher:
    return node.create_publisher(topic.msg_class(), topic.name, qos_profile(topic))


def subscription(node: Node, topic: TopicSpec, callback: Callable[[Any], None], *, depth: int | None = None) -> Subscription:
    """``callback`` takes ``Any``: the message class is the topic's, known only at run time.

    ``depth`` replaces the topic's history depth on this end only (the two ends need not agree on it): a
    subscriber that must not lose a message while its process is held up keeps more than the topic's depth.
    """
    qos = qos_profile(topic) if depth is None else with_depth(qos_profile(topic), depth)
    return node.create_subscription(topic.msg_class(), topic.name, callback, qos)


def envelope_subscription(node: Node, topic: TopicSpec, cls: type[E], callback: Callable[[E], None]) -> Subscription:
    warned = False

    def receive(msg: String) -> None:
        nonlocal warned
        try:
            value = envelope_from_msg(msg, cls)
        except EncodingError as error:
            if not warned:
                node.get_logger().warn(f'ignoring malformed {topic.name} messages: {error} (logged once)')
                warned = True
            return
        callback(value)

    return subscription(node, topic, receive)
