"""``recognize_demonstrations``: build the primitive database from recorded demonstrations.

    recognize_demonstrations bags/maze/demo_1 bags/maze/demo_2 bags/maze/demo_3 --database var/maze/observed.db

Task-generic (``--task``, default maze; see :mod:`lfo_primitives_ros.bindings`): each bag is read in
its recorded order through the same recogniser and the same inputs the ``primitive_recognizer`` node
runs live, so a bag gives the same instances whether it is replayed into the graph or read here
(without a graph, in a second). The task's recogniser parameters are options (the maze:
``--layout``, the hockey: ``--table``); the database records that file (its name and content hash), so
the selector and the harnesses refuse it on another layout, and adding to a database built for
another is refused here. The database is written once every bag has been read whole
(one transaction per instance, one per bag's environment-model samples), so a bad bag stores nothing. A
recording with no game events (a cell with no referee) is read as one game with ``--one-game``.
A bag holding intent labels (``/sim/demonstrator/intent``, recorded from the
scripted demonstrator) is also checked: the table printed says how many recognised instances agree
with what the demonstrator intended, in kind and within ``--tolerance`` seconds at both ends (the
task's own by default: the maze 0.2 s, the hockey 0.1 s), then the agreement per kind and the
confusion table over all bags (which kind was recognised over each label's span, ``-`` for none).

A bag that cannot be read, or lacks a topic the recogniser needs or (without ``--one-game``) the
task's game-event topic, stops the command (exit code 2) with the bag and the problem named,
before anything is stored.
"""

from __future__ import annotations

import argparse
import math
import sys
from collections import Counter
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from rclpy.serialization import deserialize_message
from std_msgs.msg import String

from lfo_msgs_py import codecs, topics
from lfo_msgs_py.envelope import EncodingError
from lfo_msgs_py.ros.params import Param, ParameterError
from lfo_msgs_py.values import GameEvent, GameEventKind, IntentLabel, PrimitiveInstance
from lfo_primitives_ros.bags.store import BagError, open_bag, read_messages
from lfo_primitives_ros.bindings import TASK_NAMES, Recognition, TaskBinding, load_task, task_environment
from lfo_primitives_ros.framework.database import DatabaseError, ModelSample, PrimitiveDatabase
from lfo_primitives_ros.framework.segments import NONE, Agreement, Segment, agreement, confusion, labelled_segments

__all__ = ['BagRecognition', 'main', 'recognise_bag']


@dataclass(frozen=True, kw_only=True)
class BagRecognition:
    instances: list[PrimitiveInstance]
    labelled: list[Segment]
    """The demonstrator's intents as segments (empty for a bag of a real person)."""
    samples: list[ModelSample]
    """The environment-model samples observed in the bag."""

    @property
    def recognised(self) -> list[Segment]:
        return [Segment(i.kind, i.start_ns, i.end_ns) for i in self.instances]

    def agreement(self, *, tolerance_s: float) -> Agreement:
        return agreement(self.recognised, self.labelled, tolerance_s=tolerance_s)


def recognise_bag(path: Path, task: TaskBinding, recognition: Recognition, *, one_game: bool = False) -> BagRecognition:
    """Every instance in a bag (and its intent labels); raises BagError naming the bag if it cannot be used."""
    info = open_bag(path)
    inputs = {feed.topic.name: feed for feed in task.recognizer_inputs if feed.required or feed.topic.name in info.topics}
    needed = [*inputs, *([] if one_game else [task.game_events.name])]
    missing = [name for name in needed if name not in info.topics]
    if missing:
        raise BagError(f'{path}: no {", ".join(missing)}: not a recording of a {task.name} cell')
    recognition.source = str(path)
    classes = {name: feed.topic.msg_class() for name, feed in inputs.items()}
    instances: list[PrimitiveInstance] = []
    samples: list[ModelSample] = []
    labels: dict[int, list[tuple[int, str]]] = {}
    given: dict[int, int] = {}
    """When each game's last label was recorded."""
    ends: dict[int, int] = {}
    """When each game that finished did: its goal (the maze), its final whistle (hockey)."""
    starts: dict[int, int] = {}
    for message in read_messages(info, topics=[*needed, topics.SIM_INTENT.name]):
        try:
            if message.topic in inputs:
                msg = deserialize_message(message.data, classes[message.topic])
                instances += inputs[message.topic].feed(recognition, msg)
            elif message.topic == task.game_events.name:
                event = codecs.envelope_from_msg(deserialize_message(message.data, String), GameEvent)
                instances += recognition.on_game_event(event)
                if event.kind in (GameEventKind.GOAL, GameEventKind.ENDED):
                    ends[event.game] = event.stamp_ns
                elif event.kind is GameEventKind.STARTED:
                    starts.setdefault(event.game, event.stamp_ns)
            else:
                label = codecs.envelope_from_msg(deserialize_message(message.data, String), IntentLabel)
                labels.setdefault(label.game, []).append((label.stamp_ns, label.kind))
                given[label.game] = message.timestamp_ns
        except EncodingError as error:
            raise BagError(f'{path}: a {message.topic} message at {message.timestamp_ns} ns is malformed: {error}') from None
        samples += recognition.take_samples()
    labelled = [segment for game, changes in sorted(labels.items()) if game in ends
                for segment in labelled_segments(changes, _last_label_end(changes[-1][0], given[game], ends[game]))]
    return BagRecognition(instances=instances, labelled=_refereed(labelled, starts, ends), samples=samples)


def _refereed(labelled: list[Segment], starts: dict[int, int], ends: dict[int, int]) -> list[Segment]:
    """The labels of play inside the referee's games: recognition follows the games it judges, and a person
    (the scripted one's labels number games their own way) may play on between a final whistle and the next serve."""
    spans = [(start, ends.get(game, math.inf)) for game, start in starts.items()]  # a game the bag ends in: to its end
    if not spans:
        return labelled
    return [segment for segment in labelled if any(start <= segment.start_ns < end for start, end in spans)]


def _last_label_end(stamp_ns: int, given_ns: int, game_end_ns: int) -> int:
    """Where a game's last label ends: the game's end, or, for a label given when its instance ended (the hockey
    person labels an instance once it knows its kind), when it was given; the instance after it has no label."""
    return given_ns if stamp_ns + _GIVEN_AT_END_NS < given_ns < game_end_ns else game_end_ns


_GIVEN_AT_END_NS = 50_000_000
"""A label recorded this long after its stamp was given when its instance ended (a label given as it begins
reaches the bag within a few milliseconds)."""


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


def _by_kind(rows: Sequence[tuple[str, BagRecognition]], kinds: Sequence[str], tolerance_s: float) -> str:
    """Agreement per kind over all the bags with labels, and the confusion table: recognised (rows) x intended.

    Each bag is paired on its own (their clocks may all start at zero), then the counts are summed.
    """
    labelled = [r for _, r in rows if r.labelled]
    if not labelled:
        return ''
    totals: Counter[tuple[str, int]] = Counter()
    table: Counter[tuple[str, str]] = Counter()
    for result in labelled:
        for kind, counts in result.agreement(tolerance_s=tolerance_s).by_kind.items():
            totals.update({(kind, i): n for i, n in enumerate(counts)})
        table.update(confusion(result.recognised, result.labelled, tolerance_s=tolerance_s))
    names = [*kinds, NONE]
    width = max(len(k) for k in names) + 2

    def share(kind: str) -> str:
        matched, most = totals[kind, 0], max(totals[kind, 1], totals[kind, 2])
        return f'{kind} {matched}/{most} ({matched / max(most, 1):.0%})'
    lines = [f'agreement per kind (within {tolerance_s:g} s): ' + '  '.join(share(k) for k in sorted({k for k, _ in totals})),
             f'confusion (rows recognised, columns intended; {NONE}: none within {tolerance_s:g} s)',
             f'{"":<{width}}' + ''.join(f'{k:>{width}}' for k in names)]
    lines += [f'{row:<{width}}' + ''.join(f'{table[row, column]:>{width}}' for column in names) for row in names]
    return '\n'.join(lines)


def _add_options(parser: argparse.ArgumentParser, params: Sequence[Param]) -> None:
    """The task's recogniser parameters as options, with the node's defaults and descriptions."""
    for param in params:
        parser.add_argument(f'--{param.name.replace("_", "-")}', dest=param.name, type=param.type, default=param.default,
                            help=param.description)


def main(argv: Sequence[str] | None = None) -> int:
    arguments = list(sys.argv[1:] if argv is None else argv)
    chooser = argparse.ArgumentParser(add_help=False)
    chooser.add_argument('--task', default='maze', choices=TASK_NAMES)
    task = load_task(chooser.parse_known_args(arguments)[0].task)
    parser = argparse.ArgumentParser(prog='recognize_demonstrations', description=__doc__.split('\n\n')[0])
    parser.add_argument('bags', nargs='+', type=Path)
    parser.add_argument('--task', default='maze', choices=TASK_NAMES, help='the task the bags are recordings of')
    parser.add_argument('--database', type=Path, required=True, help='the primitive database to write')
    parser.add_argument('--replace', action='store_true', help='start the database afresh if it exists')
    parser.add_argument('--tolerance', type=float, default=task.recognition_tolerance_s,
                        help=f'boundary tolerance (s) against intent labels (default {task.recognition_tolerance_s:g})')
    parser.add_argument('--one-game', action='store_true',
                        help='read each bag as one game, without game events (a cell with no referee)')
    _add_options(parser, task.recognizer_params)
    args = parser.parse_args(arguments)
    config = {param.name: getattr(args, param.name) for param in task.recognizer_params}
    try:
        environment = task_environment(task, config)
        results = []
        for bag in args.bags:
            recognition = task.make_recognizer(config, not args.one_game)
            results.append((bag.name, recognise_bag(bag, task, recognition, one_game=args.one_game)))
        if args.replace:
            for suffix in ('', '-wal', '-shm'):
                Path(f'{args.database}{suffix}').unlink(missing_ok=True)
        args.database.parent.mkdir(parents=True, exist_ok=True)
        with PrimitiveDatabase(args.database, create=True, task=task.name, environment=environment) as database:
            for _, result in results:
                for instance in result.instances:
                    database.add(instance)
                database.add_samples(result.samples)
            total, samples = database.count(), database.sample_counts()
    except (BagError, ParameterError, DatabaseError, OSError) as error:
        print(f'recognize_demonstrations: {error}', file=sys.stderr)
        return 2
    print(_table(results, args.tolerance))
    by_kind = _by_kind(results, task.kinds, args.tolerance)
    if by_kind:
        print(by_kind)
    models = ''.join(f', {model} {n}' for model, n in sorted(samples.items()))
    print(f'{args.database}: {total} instances' + (f'; environment-model samples:{models[1:]}' if samples else '')
          + f'; built for {environment}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
