"""``recognize_demonstrations``: build the primitive database from recorded demonstrations.

    recognize_demonstrations bags/maze/demo_1 bags/maze/demo_2 bags/maze/demo_3 --database var/maze/observed.db

Each bag is read in its recorded order through the same :class:`~lfo_primitives_ros.maze.recognition.PlayObserver`
the ``primitive_recognizer`` node runs live, so a bag gives the same instances whether it is
replayed into the graph or read here (without a graph, in a second). The database is written once
every bag has been read whole (one transaction per instance), so a bad bag stores nothing. A
recording with no game events (a cell with no referee) is read as one game with ``--one-game``.
A bag holding intent labels (``/sim/demonstrator/intent``, recorded from the
scripted demonstrator) is also checked: the table printed says how many recognised instances agree
with what the demonstrator intended, in kind and within ``--tolerance`` seconds at both ends.

A bag that cannot be read, or lacks the marble, tilt or (without ``--one-game``) game-event topic,
stops the command (exit code 2) with the bag and the problem named, before anything is stored.
"""

from __future__ import annotations

import argparse
import sys
from collections import Counter
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from nav_msgs.msg import Odometry
from rclpy.serialization import deserialize_message
from sensor_msgs.msg import JointState
from std_msgs.msg import String

from lfo_msgs_py import codecs, topics
from lfo_msgs_py.envelope import EncodingError
from lfo_msgs_py.values import GameEvent, GameEventKind, IntentLabel, PrimitiveInstance
from lfo_primitives_ros.bags.store import BagError, open_bag, read_messages
from lfo_primitives_ros.bringup.description import resolve_config_path
from lfo_primitives_ros.framework.database import DatabaseError, PrimitiveDatabase
from lfo_primitives_ros.framework.segments import Agreement, Segment, agreement, labelled_segments
from lfo_primitives_ros.maze.layout import LayoutError, load_layout
from lfo_primitives_ros.maze.recognition import MazeRecognizer, PlayObserver
from lfo_primitives_ros.maze.task import ContactParams

__all__ = ['BagRecognition', 'main', 'recognise_bag']

MARBLE = topics.vision_topic('marble')
_NEEDED = (MARBLE.name, topics.MAZE_JOINT_STATES.name, topics.MAZE_GAME_EVENTS.name)


@dataclass(frozen=True, kw_only=True)
class BagRecognition:
    instances: list[PrimitiveInstance]
    labelled: list[Segment]
    """The demonstrator's intents as segments (empty for a bag of a real person)."""

    def agreement(self, *, tolerance_s: float) -> Agreement:
        recognised = [Segment(i.kind, i.start_ns, i.end_ns) for i in self.instances]
        return agreement(recognised, self.labelled, tolerance_s=tolerance_s)


def recognise_bag(path: Path, observer: PlayObserver, *, one_game: bool = False) -> BagRecognition:
    """Every instance in a bag (and its intent labels); raises BagError naming the bag if it cannot be used."""
    info = open_bag(path)
    needed = _NEEDED[:2] if one_game else _NEEDED
    missing = [name for name in needed if name not in info.topics]
    if missing:
        raise BagError(f'{path}: no {", ".join(missing)}: not a recording of a maze cell')
    observer.recognizer.source = str(path)
    instances: list[PrimitiveInstance] = []
    labels: dict[int, list[tuple[int, str]]] = {}
    goals: dict[int, int] = {}
    for message in read_messages(info, topics=[*_NEEDED, topics.SIM_INTENT.name]):
        try:
            if message.topic == MARBLE.name:
                instances += observer.on_marble(codecs.object_state_from_msg(deserialize_message(message.data, Odometry)))
            elif message.topic == topics.MAZE_JOINT_STATES.name:
                observer.on_tilt(codecs.board_tilt_from_msg(deserialize_message(message.data, JointState)))
            elif message.topic == topics.MAZE_GAME_EVENTS.name:
                event = codecs.envelope_from_msg(deserialize_message(message.data, String), GameEvent)
                instances += observer.on_game_event(event)
                if event.kind is GameEventKind.GOAL:
                    goals[event.game] = event.stamp_ns
            else:
                label = codecs.envelope_from_msg(deserialize_message(message.data, String), IntentLabel)
                labels.setdefault(label.game, []).append((label.stamp_ns, label.kind))
        except EncodingError as error:
            raise BagError(f'{path}: a {message.topic} message at {message.timestamp_ns} ns is malformed: {error}') from None
    labelled = [segment for game, changes in sorted(labels.items()) if game in goals
                for segment in labelled_segments(changes, goals[game])]
    return BagRecognition(instances=instances, labelled=labelled)


def _table(rows: Sequence[tuple[str, BagRecognition]], tolerance_s: float) -> str:
    lines = [f'{"bag":<24} {"instances":>9}  {"kinds":<58} {"agree":>9} {"worst":>7}']
    for name, result in rows:
        kinds = Counter(i.kind for i in result.instances)
        text = ' '.join(f'{k}:{n}' for k, n in sorted(kinds.items()))
        if result.labelled:
            a = result.agreement(tolerance_s=tolerance_s)
            agree, worst = f'{a.matched}/{max(a.recognised, a.labelled)}', f'{a.worst_boundary_s:.2f} s'
        else:
            agree = worst = '-'
        lines.append(f'{name:<24} {len(result.instances):>9}  {text:<58} {agree:>9} {worst:>7}')
    return '\n'.join(lines)


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog='recognize_demonstrations', description=__doc__.split('\n\n')[0])
    parser.add_argument('bags', nargs='+', type=Path)
    parser.add_argument('--database', type=Path, required=True, help='the primitive database to write')
    parser.add_argument('--replace', action='store_true', help='start the database afresh if it exists')
    parser.add_argument('--layout', default='maze/layouts/serpentine.yaml',
                        help='layout file; a relative path is looked up in the installed config directory')
    parser.add_argument('--tolerance', type=float, default=0.2, help='boundary tolerance (s) against intent labels')
    parser.add_argument('--one-game', action='store_true',
                        help='read each bag as one game, without game events (a cell with no referee)')
    args = parser.parse_args(argv)
    try:
        layout = load_layout(resolve_config_path(args.layout))
        results = []
        for bag in args.bags:
            observer = PlayObserver(MazeRecognizer(layout, ContactParams(), source=''), follow_games=not args.one_game)
            results.append((bag.name, recognise_bag(bag, observer, one_game=args.one_game)))
        if args.replace:
            for suffix in ('', '-wal', '-shm'):
                Path(f'{args.database}{suffix}').unlink(missing_ok=True)
        args.database.parent.mkdir(parents=True, exist_ok=True)
        with PrimitiveDatabase(args.database, create=True) as database:
            for _, result in results:
                for instance in result.instances:
                    database.add(instance)
            total = database.count()
    except (BagError, LayoutError, DatabaseError, OSError) as error:
        print(f'recognize_demonstrations: {error}', file=sys.stderr)
        return 2
    print(_table(results, args.tolerance))
    print(f'{args.database}: {total} instances')
    return 0


if __name__ == '__main__':
    sys.exit(main())
