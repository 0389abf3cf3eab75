"""rclpy QoS profiles for the kinds of :class:`lfo_msgs_py.topics.QosKind`."""

from __future__ import annotations

from rclpy.qos import (
    DurabilityPolicy,
    HistoryPolicy,
    QoSProfile,
    ReliabilityPolicy,
)

from lfo_msgs_py.topics import QosKind, TopicSpec

__all__ = ['SENSOR_DATA_DEPTH', 'qos_profile', 'with_depth']


def _reliable(depth: int, durability: DurabilityPolicy = DurabilityPolicy.VOLATILE) -> QoSProfile:
    return QoSProfile(
        history=HistoryPolicy.KEEP_LAST,
        depth=depth,
        reliability=ReliabilityPolicy.RELIABLE,
        durability=durability,
    )


SENSOR_DATA_DEPTH = 30
"""Half a second of 60 Hz images: ROS's sensor-data profile keeps 5 (83 ms), and a tracker held up that long by a
busy machine (its process not scheduled, a slow frame) lost the frames that came meanwhile: 61 of 3601 in ten
minutes. Best effort still keeps a slow subscriber from ever holding up the camera."""

_PROFILES: dict[QosKind, QoSProfile] = {
    QosKind.SENSOR_DATA: QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=SENSOR_DATA_DEPTH,
                                    reliability=ReliabilityPolicy.BEST_EFFORT, durability=DurabilityPolicy.VOLATILE),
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


def with_depth(profile: QoSProfile, depth: int) -> QoSProfile:
    """``profile`` keeping ``depth`` messages: the depth is one end's own, so the two ends stay compatible."""
    return QoSProfile(history=profile.history, depth=depth, reliability=profile.reliability,
                      durability=profile.durability)
