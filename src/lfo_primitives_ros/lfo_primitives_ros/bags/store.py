"""rosbag2 bags as the graph records and replays them: mcap, standard metadata, clear errors.

Bags written here are ordinary rosbag2 bags (a folder with ``metadata.yaml`` and an mcap file),
so ``ros2 bag info`` and ``ros2 bag play`` on a robot PC read them. Their metadata's
``custom_data`` says where they came from (``origin``: a person, or the scripted demonstrator).
A bag may be written with zstd compression of the mcap's chunks (``compression='zstd'``, what
``ros2 bag record --storage-preset-profile zstd_fast`` writes): every mcap reader, ``ros2 bag play``
included, reads it as it is, where rosbag2's own file or message compression would need its plugin.
Opening a bag checks it whole before anything is replayed: a folder without metadata, a truncated
or corrupt storage file, or a bag of topics nobody asked for gets a :class:`BagError` naming the
bag and the problem.
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import yaml
from rosbags.interfaces import Connection
from rosbags.rosbag2 import CompressionFormat, CompressionMode, Reader, ReaderError, StoragePlugin, Writer, WriterError
from rosbags.typesys import Stores, get_typestore

__all__ = ['COMPRESSIONS', 'BagError', 'BagInfo', 'BagRecorder', 'RecordedMessage', 'open_bag', 'read_messages', 'string_data']

_TYPESTORE = get_typestore(Stores.ROS2_JAZZY)
COMPRESSIONS = ('none', 'zstd')


class BagError(RuntimeError):
    """A bag that cannot be written or replayed as asked."""


@dataclass(frozen=True, slots=True)
class RecordedMessage:
    topic: str
    msg_type: str
    timestamp_ns: int
    data: bytes


@dataclass(frozen=True, kw_only=True)
class BagInfo:
    path: Path
    topics: dict[str, str]
    """Topic name to its interface (``sensor_msgs/msg/JointState``)."""
    message_count: int
    counts: dict[str, int]
    """Topic name to its number of messages (0 for a topic recorded that stayed silent), as ``ros2 bag info`` lists them."""
    start_ns: int
    end_ns: int
    custom_data: dict[str, str]


class BagRecorder:
    """Writes raw CDR messages to a new mcap bag, its chunks zstd-compressed if asked; ``close`` finishes the metadata."""

    def __init__(self, path: str | Path, *, custom_data: Mapping[str, str] | None = None, compression: str = 'none') -> None:
        self.path = Path(path)
        if self.path.exists():
            raise BagError(f'{self.path} exists already; a recording never overwrites a bag')
        if compression not in COMPRESSIONS:
            raise BagError(f"compression {compression!r}: one of {', '.join(COMPRESSIONS)}")
        try:
            self._writer = Writer(self.path, version=9, storage_plugin=StoragePlugin.MCAP)
            if compression == 'zstd':
                self._writer.set_compression(CompressionMode.STORAGE, CompressionFormat.ZSTD)
            for key, value in (custom_data or {}).items():
                self._writer.set_custom_data(key, value)
            self._writer.open()
        except WriterError as error:
            raise BagError(f'cannot create bag {self.path}: {error}') from None
        self._connections: dict[str, Connection] = {}
        self.count = 0

    def add_topic(self, topic: str, msg_type: str) -> Connection:
        """Put the topic in the bag, messages or not (as ``ros2 bag record`` does for what it subscribed):
        a replay asking for a topic that was recorded but stayed silent then gets none, not an error."""
        connection = self._connections.get(topic)
        if connection is None:
            connection = self._connections[topic] = self._writer.add_connection(topic, msg_type, typestore=_TYPESTORE)
        return connection

    def write(self, topic: str, msg_type: str, timestamp_ns: int, data: bytes) -> None:
        self._writer.write(self.add_topic(topic, msg_type), timestamp_ns, data)
        self.count += 1

    def close(self) -> None:
        self._writer.close()


def open_bag(path: str | Path) -> BagInfo:
    """Check a bag and describe it; raises BagError for anything that cannot be replayed."""
    path = Path(path)
    if not path.is_dir():
        raise BagError(f'{path} is not a rosbag2 bag (a folder with metadata.yaml)')
    metadata = path / 'metadata.yaml'
    if not metadata.is_file():
        raise BagError(f'{path} has no metadata.yaml: not a rosbag2 bag, or its recording never finished')
    try:
        with Reader(path) as reader:
            topics = {name: info.msgtype for name, info in reader.topics.items()}
            counts = {name: info.msgcount for name, info in reader.topics.items()}
            count, start, end = reader.message_count, reader.start_time, reader.end_time
            for _ in reader.messages():  # read it through once: a truncated file fails here, not mid-replay
                pass
    except (ReaderError, OSError, ValueError, KeyError) as error:
        raise BagError(f'{path}: cannot be read ({error})') from None
    try:
        custom = (yaml.safe_load(metadata.read_text())['rosbag2_bagfile_information'].get('custom_data') or {})
    except (yaml.YAMLError, KeyError, TypeError) as error:
        raise BagError(f'{path}: metadata.yaml is malformed ({error})') from None
    return BagInfo(path=path, topics=topics, message_count=count, counts=counts, start_ns=start, end_ns=end,
                   custom_data={str(k): str(v) for k, v in custom.items()})


def string_data(message: RecordedMessage) -> str:
    """The text of a recorded ``std_msgs/msg/String`` (an envelope), read without rclpy."""
    if message.msg_type != 'std_msgs/msg/String':
        raise BagError(f'{message.topic} carries {message.msg_type}, not std_msgs/msg/String')
    try:
        return _TYPESTORE.deserialize_cdr(message.data, message.msg_type).data
    except Exception as error:  # rosbags raises assorted errors for bytes that are not this type
        raise BagError(f'a {message.topic} message is not a valid std_msgs/msg/String: {error}') from None


def read_messages(info: BagInfo, *, topics: Sequence[str] = (), start_offset_ns: int = 0) -> Iterator[RecordedMessage]:
    """The bag's messages in time order, of ``topics`` (all when empty), from ``start_offset_ns`` on.

    Topics the bag lacks raise BagError here, before the first message, not when iteration starts.
    """
    unknown = sorted(set(topics) - set(info.topics))
    if unknown:
        raise BagError(f'{info.path} has no topic(s) {", ".join(unknown)}; it has {", ".join(sorted(info.topics))}')
    return _messages(info, topics, start_offset_ns)


def _messages(info: BagInfo, topics: Sequence[str], start_offset_ns: int) -> Iterator[RecordedMessage]:
    try:
        with Reader(info.path) as reader:
            connections = [c for c in reader.connections if not topics or c.topic in topics]
            for connection, timestamp, data in reader.messages(connections=connections,
                                                               start=info.start_ns + start_offset_ns):
                yield RecordedMessage(connection.topic, connection.msgtype, timestamp, bytes(data))
    except (ReaderError, OSError) as error:
        raise BagError(f'{info.path}: cannot be read ({error})') from None
