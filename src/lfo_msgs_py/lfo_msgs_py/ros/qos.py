"""rclpy QoS profiles for the kinds of :class:`lfo_msgs_py.topics.QosKind`."""

from __future__ import annotations

from rclpy.qos import (
    DurabilityPolicy,
    HistoryPolicy,
    QoSProfile,
    ReliabilityPolicy,
    qos_profile_sensor_data,
)

from lfo_msgs_py.topics import QosKind, TopicSpec

__all__ = ['qos_profile']


def _reliable(depth: int, durability: DurabilityPolicy = DurabilityPolicy.VOLATILE) -> QoSProfile:
    return QoSProfile(
        history=HistoryPolicy.KEEP_LAST,
        depth=depth,
        reliability=ReliabilityPolicy.RELIABLE,
        durability=durability,
    )


_PROFILES: dict[QosKind, QoSProfile] = {
    QosKind.SENSOR_DATA: qos_profile_sensor_data,
    QosKind.STATE: _reliable(10),
    QosKind.COMMAND: _reliable(1),
    QosKind.LATCHED: _reliable(1, DurabilityPolicy.TRANSIENT_LOCAL),
    QosKind.EVENTS: _reliable(100, DurabilityPolicy.TRANSIENT_LOCAL),
    QosKind.CLOCK: _reliable(1),
    QosKind.DIAGNOSTICS: _reliable(10),
}


def qos_profile(topic: TopicSpec | QosKind) -> QoSProfile:
    """The profile to publish and subscribe ``topic`` with, the same on both ends."""
    return _PROFILES[topic.qos if isinstance(topic, TopicSpec) else topic]
