"""bag_record and bag_play as processes: a recording replays as it was; bad bags are named."""

from __future__ import annotations

import signal
import time
from pathlib import Path

import pytest
from sensor_msgs.msg import JointState
from std_msgs.msg import String

from lfo_msgs_py import codecs, topics
from lfo_msgs_py.ros.endpoints import publisher, subscription
from lfo_msgs_py.values import KnobAngles
from lfo_primitives_ros.bags.store import BagRecorder, open_bag
from support.ros_graph import GraphProbe, ProcessRunner, executable

pytestmark = pytest.mark.integration
RECORD = executable('lfo_primitives_ros', 'bag_record')
PLAY = executable('lfo_primitives_ros', 'bag_play')


def _record(processes: ProcessRunner, probe: GraphProbe, bag: Path, count: int = 60) -> None:
    recorder = processes.start([RECORD, '--ros-args', '-p', f'output:={bag}', '-p',
                                "topics:=['/maze/knobs', '/chatter']", '-p', 'origin:=test person'], name='record')
    knobs = publisher(probe.node, topics.MAZE_KNOBS)
    chatter = probe.node.create_publisher(String, '/chatter', 10)
    assert probe.spin_until(lambda: knobs.get_subscription_count() > 0 and chatter.get_subscription_count() > 0, 30)
    for i in range(count):
        knobs.publish(codecs.knobs_to_msg(KnobAngles(stamp_ns=i, x=0.01 * i, y=-0.01 * i)))
        chatter.publish(String(data=f'message {i}'))
        probe.spin_until(lambda: False, 0.01)
    probe.spin_until(lambda: False, 0.5)
    recorder.signal(signal.SIGINT)
    assert recorder.wait(10) == 0
    assert f'{count * 2} messages' in recorder.output()


def test_a_recording_replays_in_order_with_its_timing(processes: ProcessRunner, probe: GraphProbe, tmp_path: Path) -> None:
    bag = tmp_path / 'demo'
    _record(processes, probe, bag)
    info = open_bag(bag)
    assert info.topics == {'/maze/knobs': 'sensor_msgs/msg/JointState', '/chatter': 'std_msgs/msg/String'}
    assert info.message_count == 120 and info.custom_data['origin'] == 'test person'
    recorded_s = (info.end_ns - info.start_ns) / 1e9

    received: list[tuple[float, JointState]] = []
    subscription(probe.node, topics.MAZE_KNOBS, lambda m: received.append((time.monotonic(), m)))
    player = processes.start([PLAY, '--ros-args', '-p', f'bag:={bag}', '-p', 'rate:=0.5', '-p',
                              "topics:=['/maze/knobs']", '-p', 'wait_for_subscribers_s:=60.0'], name='play')
    assert probe.spin_until(lambda: len(received) == 60, 20), len(received)
    assert player.wait(10) == 0  # exits by itself once played
    assert [codecs.knobs_from_msg(m).x for _, m in received] == pytest.approx([0.01 * i for i in range(60)])
    # Paced by the recording's stamps at half speed: never faster (arrival may lag on a busy machine, not lead).
    played_s = received[-1][0] - received[0][0]
    assert recorded_s / 0.5 * 0.9 <= played_s <= recorded_s / 0.5 * 1.5


@pytest.mark.parametrize('damage', ['truncated', 'no_metadata', 'not_a_bag'])
def test_a_bad_bag_is_refused_naming_it(processes: ProcessRunner, tmp_path: Path, damage: str) -> None:
    bag = tmp_path / 'bag'
    recorder = BagRecorder(bag)
    for i in range(200):
        recorder.write('/chatter', 'std_msgs/msg/String', i, b'\x00\x01\x00\x00\x05\x00\x00\x00hello\x00')
    recorder.close()
    if damage == 'truncated':
        storage = next(bag.glob('*.mcap'))
        storage.write_bytes(storage.read_bytes()[:-100])
    elif damage == 'no_metadata':
        (bag / 'metadata.yaml').unlink()
    else:
        bag = tmp_path / 'notes.txt'
        bag.write_text('hello')
    code, output = processes.run([PLAY, '--ros-args', '-p', f'bag:={bag}'], name='play')
    assert code == 2
    assert f"parameter 'bag': {bag}" in output
    assert 'Traceback' not in output


def test_playing_a_topic_the_bag_lacks_is_refused(processes: ProcessRunner, tmp_path: Path) -> None:
    bag = tmp_path / 'bag'
    recorder = BagRecorder(bag)
    recorder.write('/chatter', 'std_msgs/msg/String', 0, b'\x00\x01\x00\x00\x01\x00\x00\x00\x00\x00\x00\x00')
    recorder.close()
    code, output = processes.run([PLAY, '--ros-args', '-p', f'bag:={bag}', '-p', "topics:=['/maze/knobs']"], name='play')
    assert code == 2 and 'has no topic(s) /maze/knobs; it has /chatter' in output


def test_playing_to_a_topic_nobody_listens_to_is_told_and_the_bag_still_played(processes: ProcessRunner,
                                                                               tmp_path: Path) -> None:
    bag = tmp_path / 'bag'
    recorder = BagRecorder(bag)
    recorder.write('/chatter', 'std_msgs/msg/String', 0, b'\x00\x01\x00\x00\x01\x00\x00\x00\x00\x00\x00\x00')
    recorder.close()
    code, output = processes.run([PLAY, '--ros-args', '-p', f'bag:={bag}', '-p', 'wait_for_subscribers_s:=0.3'],
                                 name='play')
    assert code == 0 and 'played 1 messages' in output
    assert 'playing with no subscriber on /chatter after 0.3 s' in output


def test_recording_never_overwrites_a_bag(processes: ProcessRunner, tmp_path: Path) -> None:
    (tmp_path / 'bag').mkdir()
    code, output = processes.run([RECORD, '--ros-args', '-p', f'output:={tmp_path / "bag"}', '-p', "topics:=['/x']"],
                                 name='record')
    assert code == 2 and 'exists already' in output
