"""The hockey binding live: the recogniser on a replayed demonstration finds what the command finds; the agent's observations."""

from __future__ import annotations

import math
from pathlib import Path

from nav_msgs.msg import Odometry

from lfo_msgs_py import codecs, frames, topics
from lfo_msgs_py.ros.endpoints import publisher
from lfo_msgs_py.values import ObjectState
from lfo_primitives_ros.bags.store import BagRecorder, open_bag, read_messages
from lfo_primitives_ros.bindings import load_task
from lfo_primitives_ros.framework.database import PrimitiveDatabase
from lfo_primitives_ros.hockey import task
from lfo_primitives_ros.nodes.recognize_demonstrations import recognise_bag
from support.ros_graph import REPO_ROOT, GraphProbe, ProcessRunner, executable

RECOGNIZER = executable('lfo_primitives_ros', 'primitive_recognizer')
PLAY = executable('lfo_primitives_ros', 'bag_play')
SHIPPED = sorted((REPO_ROOT / 'bags' / 'hockey').glob('demo_*'))[0]
REPLAY_S = 15.0
"""Of the shipped bag's play, replayed at its recorded speed: the recogniser keeps 1000 messages of each input
(``RECORDING_DEPTH``), so a recogniser held up for seconds by a busy machine takes every sighting in late."""


def _first_seconds(bag: Path, seconds: float, out: Path) -> Path:
    """The bag's first ``seconds`` as a bag of its own (what the live node and the command both read)."""
    info = open_bag(bag)
    recorder = BagRecorder(out)
    for message in read_messages(info):
        if message.timestamp_ns - info.start_ns <= seconds * 1e9:
            recorder.write(message.topic, message.msg_type, message.timestamp_ns, message.data)
    recorder.close()
    return out


def test_the_recognizer_finds_in_a_replayed_bag_what_the_command_finds_in_the_file(
        processes: ProcessRunner, probe: GraphProbe, tmp_path: Path) -> None:
    hockey = load_task('hockey')
    database = tmp_path / 'live.db'
    bag = _first_seconds(SHIPPED, REPLAY_S, tmp_path / 'first')
    recorded = open_bag(bag).topics  # the first bag has no /hockey/paddle_state: the robot's paddle is optional
    replayed = [feed.topic.name for feed in hockey.recognizer_inputs if feed.topic.name in recorded] + [hockey.game_events.name]
    recognizer = processes.start([RECOGNIZER, '--ros-args', '-p', 'task:=hockey', '-p', f'database:={database}'],
                                 name='recognizer')
    recognizer.wait_for_output('recognising hockey play into', timeout=30)
    assert probe.spin_until(lambda: all(probe.node.count_subscribers(topic) for topic in replayed), 30)  # discovered
    code, output = processes.run([PLAY, '--ros-args', '-p', f'bag:={bag}', '-p', 'rate:=1.0', '-p',
                                  f'topics:={replayed}', '-p', 'wait_for_subscribers_s:=60.0'], name='play', timeout=180)
    assert code == 0, output
    expected = recognise_bag(bag, hockey, hockey.make_recognizer({'table': 'hockey/table.yaml'}, True))

    def live() -> tuple[list[str], dict[str, int]]:
        with PrimitiveDatabase(database, task='hockey') as db:
            points = db.snapshot()
            return [points.kind_names[code] for code in points.kinds], db.sample_counts()

    # Wait until as many are committed (the live node takes the last messages in after the player has ended).
    assert probe.spin_until(lambda: len(live()[0]) >= len(expected.instances), 30), \
        (live(), [i.kind for i in expected.instances], recognizer.output()[-3000:])
    kinds, samples = live()
    assert kinds == [i.kind for i in expected.instances]
    assert set(samples) == set(task.MODELS)
    # Samples need the robot's paddle (100 Hz) at each of its impacts: a busy machine may drop one of its
    # messages live, which the instances do not depend on.
    assert 0.8 * len(expected.samples) <= sum(samples.values()) <= len(expected.samples)


def _odometry(frame: str, name: str, stamp_ns: int, x: float, y: float) -> Odometry:
    return codecs.object_state_to_msg(ObjectState(stamp_ns=stamp_ns, frame_id=frame, object_name=name, x=x, y=y, vx=1.0,
                                                  vy=0.0))


def test_the_agent_sees_each_puck_sighting_with_its_own_paddle_and_ignores_what_does_not_decode(probe: GraphProbe) -> None:
    seen: list[task.Observation] = []
    observations = load_task('hockey').observe(probe.node, seen.append, True)
    puck, paddle = publisher(probe.node, topics.vision_topic('puck')), publisher(probe.node, topics.HOCKEY_PADDLE_STATE)
    assert probe.spin_until(lambda: puck.get_subscription_count() and paddle.get_subscription_count(), 10)
    puck.publish(_odometry(frames.TABLE, 'puck', 1_000, 0.1, 0.2))
    assert probe.spin_until(lambda: len(seen) == 1, 10)
    assert math.isnan(seen[0].paddle_x)  # its paddle not known yet: no state to decide in
    paddle.publish(_odometry(frames.TABLE, 'paddle', 2_000, -0.8, 0.05))
    probe.spin_until(lambda: False, 0.3)
    for bad in (_odometry('camera', 'puck', 3_000, 0.0, 0.0), _odometry(frames.TABLE, '', 3_000, 0.0, 0.0)):
        puck.publish(bad)
    puck.publish(_odometry(frames.TABLE, 'puck', 4_000, -0.3, 0.1))
    assert probe.spin_until(lambda: len(seen) == 2, 10)
    assert seen[1].state == (-0.3, 0.1, 1.0, 0.0, -0.8, 0.05) and seen[1].stamp_ns == 4_000
    assert observations.latest == seen[1] and observations.rejected == {'/vision/puck': 2}
