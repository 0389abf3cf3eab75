"""Bags written with zstd chunk compression: standard mcap, read and checked as any other bag."""

from __future__ import annotations

import struct
from pathlib import Path

import pytest
import yaml

from lfo_primitives_ros.bags.store import BagError, BagRecorder, open_bag, read_messages

_MAGIC = b'\x89MCAP0\r\n'
_CHUNK = 0x06


def _chunk_compressions(bag: Path) -> list[str]:
    """The compression named by each Chunk record of the bag's mcap file (MCAP spec: opcode, u64 length, content)."""
    data = next(bag.glob('*.mcap')).read_bytes()
    assert data.startswith(_MAGIC)
    offset, found = len(_MAGIC), []
    while offset + 9 <= len(data) - len(_MAGIC):
        opcode, length = struct.unpack_from('<BQ', data, offset)
        if opcode == _CHUNK:  # start, end, uncompressed size (u64 each), crc (u32), then the compression's name
            (name_length,) = struct.unpack_from('<I', data, offset + 9 + 28)
            found.append(data[offset + 9 + 32:offset + 9 + 32 + name_length].decode())
        offset += 9 + length
    return found


def _write(bag: Path, compression: str, count: int = 3000) -> list[tuple[str, int, bytes]]:
    """Joint states of a slowly moving arm at 100 Hz, as arm_driver publishes them (CDR, little endian)."""
    recorder = BagRecorder(bag, custom_data={'origin': 'test'}, compression=compression)
    written = []
    for i in range(count):
        payload = b'\x00\x01\x00\x00' + struct.pack('<9d', *(0.001 * i * (j + 1) for j in range(9)))
        written.append(('/hockey/joint_states', 10_000_000 * i, payload))
        recorder.write('/hockey/joint_states', 'sensor_msgs/msg/JointState', 10_000_000 * i, payload)
    recorder.close()
    return written


def test_a_compressed_bag_reads_back_as_written_and_is_smaller(tmp_path: Path) -> None:
    written = _write(tmp_path / 'zstd', 'zstd')
    _write(tmp_path / 'plain', 'none')
    info = open_bag(tmp_path / 'zstd')  # read through whole: every chunk decompresses
    assert info.message_count == len(written) and info.custom_data == {'origin': 'test'}
    assert [(m.topic, m.timestamp_ns, m.data) for m in read_messages(info)] == written
    assert set(_chunk_compressions(tmp_path / 'zstd')) == {'zstd'} and set(_chunk_compressions(tmp_path / 'plain')) == {''}
    # The mcap's own chunk compression, not rosbag2's file or message compression (which needs rosbag2's plugin).
    metadata = yaml.safe_load((tmp_path / 'zstd' / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    assert metadata['compression_mode'] == '' and metadata['storage_identifier'] == 'mcap'
    size = {name: sum(f.stat().st_size for f in (tmp_path / name).iterdir()) for name in ('zstd', 'plain')}
    assert size['zstd'] < size['plain'] / 2


def test_a_truncated_compressed_bag_is_refused(tmp_path: Path) -> None:
    _write(tmp_path / 'bag', 'zstd')
    storage = next((tmp_path / 'bag').glob('*.mcap'))
    storage.write_bytes(storage.read_bytes()[:len(storage.read_bytes()) // 2])
    with pytest.raises(BagError, match='cannot be read'):
        open_bag(tmp_path / 'bag')


def test_an_unknown_compression_is_refused_before_anything_is_written(tmp_path: Path) -> None:
    with pytest.raises(BagError, match="compression 'lz5'"):
        BagRecorder(tmp_path / 'bag', compression='lz5')
    assert not (tmp_path / 'bag').exists()


def test_a_topic_that_stayed_silent_is_in_the_bag_with_no_messages(tmp_path: Path) -> None:
    recorder = BagRecorder(tmp_path / 'bag', compression='zstd')
    recorder.add_topic('/vision/robot_paddle', 'nav_msgs/msg/Odometry')
    recorder.write('/chatter', 'std_msgs/msg/String', 0, b'\x00\x01\x00\x00\x01\x00\x00\x00\x00\x00\x00\x00')
    recorder.close()
    info = open_bag(tmp_path / 'bag')
    assert info.topics == {'/vision/robot_paddle': 'nav_msgs/msg/Odometry', '/chatter': 'std_msgs/msg/String'}
    assert info.counts == {'/vision/robot_paddle': 0, '/chatter': 1}
    assert list(read_messages(info, topics=['/vision/robot_paddle'])) == []
