"""The live hockey recogniser: a replayed demonstration gives the instances and the samples the command finds in the file."""

from __future__ import annotations

from pathlib import Path

from lfo_primitives_ros.bags.store import open_bag
from lfo_primitives_ros.bindings import load_task
from lfo_primitives_ros.framework.database import PrimitiveDatabase
from lfo_primitives_ros.hockey import task
from lfo_primitives_ros.nodes.recognize_demonstrations import recognise_bag
from support.ros_graph import REPO_ROOT, GraphProbe, ProcessRunner, executable

RECOGNIZER = executable('lfo_primitives_ros', 'primitive_recognizer')
PLAY = executable('lfo_primitives_ros', 'bag_play')
BAG = sorted((REPO_ROOT / 'bags' / 'hockey').glob('demo_*'))[0]


def test_the_recognizer_finds_in_a_replayed_bag_what_the_command_finds_in_the_file(
        processes: ProcessRunner, probe: GraphProbe, tmp_path: Path) -> None:
    hockey = load_task('hockey')
    database = tmp_path / 'live.db'
    recorded = open_bag(BAG).topics  # the first bag has no /hockey/paddle_state: the robot's paddle is optional
    replayed = [feed.topic.name for feed in hockey.recognizer_inputs if feed.topic.name in recorded] + [hockey.game_events.name]
    recognizer = processes.start([RECOGNIZER, '--ros-args', '-p', 'task:=hockey', '-p', f'database:={database}'],
                                 name='recognizer')
    recognizer.wait_for_output('recognising hockey play into', timeout=30)
    assert probe.spin_until(lambda: all(probe.node.count_subscribers(topic) for topic in replayed), 30)  # discovered
    code, output = processes.run([PLAY, '--ros-args', '-p', f'bag:={BAG}', '-p', 'rate:=2.0', '-p',
                                  f'topics:={replayed}'], name='play', timeout=180)
    assert code == 0, output
    expected = recognise_bag(BAG, hockey, hockey.make_recognizer({'table': 'hockey/table.yaml'}, True))

    def live() -> tuple[list[str], dict[str, int]]:
        with PrimitiveDatabase(database, task='hockey') as db:
            points = db.snapshot()
            return [points.kind_names[code] for code in points.kinds], db.sample_counts()

    # The last instance ends with the final whistle, the bag's last event: wait until as many are committed.
    assert probe.spin_until(lambda: len(live()[0]) >= len(expected.instances), 30), live()
    kinds, samples = live()
    assert kinds == [i.kind for i in expected.instances]
    assert set(samples) == set(task.MODELS)
    assert sum(samples.values()) == len(expected.samples)
