"""scripts/record_demonstrations.py keeps a take only if it was played out: an aborted game is no demonstration.

On a busy machine the driver lost its board link, the cell held, the game was aborted after 300 s, and the
script printed "recorded" and exited 0, leaving the bag among the demonstrations. The cell is replaced here by
one that writes the bag bag_record would have, with the game events the referee would have judged.
"""

from __future__ import annotations

import importlib.util
import subprocess
import sys
from pathlib import Path

import pytest
import yaml
from rclpy.serialization import serialize_message

from lfo_msgs_py import codecs
from lfo_msgs_py.values import GameEvent, GameEventKind
from lfo_primitives_ros.bags.store import BagRecorder
from support.ros_graph import REPO_ROOT

_SPEC = importlib.util.spec_from_file_location('record_demonstrations', REPO_ROOT / 'scripts' / 'record_demonstrations.py')
assert _SPEC is not None and _SPEC.loader is not None
record_demonstrations = importlib.util.module_from_spec(_SPEC)
sys.modules[_SPEC.name] = record_demonstrations  # its dataclasses look their module up
_SPEC.loader.exec_module(record_demonstrations)

STARTED, GOAL, ABORTED = GameEventKind.STARTED, GameEventKind.GOAL, GameEventKind.ABORTED


def _cell_playing(kinds: list[GameEventKind], *, clock_from_s: float = 0.0):
    """A stand-in for `cell FILE`: writes the bag its bag_record node was to write, holding these game events (the
    first at 1 s, the next at 2 s, ...), each as received when the recorder's clock ran (from ``clock_from_s``)."""
    def run(command: list[str], check: bool) -> subprocess.CompletedProcess:
        cell = yaml.safe_load(Path(command[-1]).read_text())
        (recorder_node,) = [node for node in cell['nodes'] if node['name'] == 'bag_record']
        recorder = BagRecorder(recorder_node['parameters']['output'])
        for i, kind in enumerate(kinds):
            message = codecs.envelope_to_msg(GameEvent(stamp_ns=(i + 1) * 10**9, game=1, kind=kind))
            received_ns = round(max(i + 1, clock_from_s) * 1e9)
            recorder.write('/maze/game_events', 'std_msgs/msg/String', received_ns, serialize_message(message))
        recorder.close()
        return subprocess.CompletedProcess(command, 0)
    return run


def _take(tmp_path: Path) -> object:
    work = tmp_path / 'work'
    work.mkdir()
    return record_demonstrations.Take(tmp=str(work), seed=1, duration_s=None, layout='maze/layouts/serpentine.yaml')


def test_an_aborted_take_is_refused_and_its_bag_is_not_kept(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(record_demonstrations.subprocess, 'run', _cell_playing([STARTED, ABORTED]))
    out = tmp_path / 'bags'
    out.mkdir()
    with pytest.raises(record_demonstrations.Refused) as refused:
        record_demonstrations.record('maze', out, _take(tmp_path))
    assert str(refused.value) == (f'recording seed 1 refused: the take did not end at the goal (its game events: '
                                  f'started, aborted); {out / "demo_1"} not kept')
    assert list(out.iterdir()) == []


def test_a_take_that_ended_at_the_goal_is_kept(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(record_demonstrations.subprocess, 'run', _cell_playing([STARTED, GOAL]))
    out = tmp_path / 'bags'
    out.mkdir()
    assert record_demonstrations.record('maze', out, _take(tmp_path)) == out / 'demo_1'
    assert (out / 'demo_1' / 'metadata.yaml').is_file()


def test_a_take_the_recorder_joined_late_is_refused(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """bag_record came up 1.8 s into a game on a busy machine: the bag missed its first two primitives."""
    monkeypatch.setattr(record_demonstrations.subprocess, 'run', _cell_playing([STARTED, GOAL], clock_from_s=2.8))
    out = tmp_path / 'bags'
    out.mkdir()
    with pytest.raises(record_demonstrations.Refused, match=r'the recorder came up 1\.80 s after the game began'):
        record_demonstrations.record('maze', out, _take(tmp_path))
    assert list(out.iterdir()) == []


def _takes(*plays: list[GameEventKind]):
    """A stand-in for `cell FILE` whose k-th run plays the k-th of ``plays``; the cell files it was given."""
    cells: list[dict] = []
    def run(command: list[str], check: bool) -> subprocess.CompletedProcess:
        cells.append(yaml.safe_load(Path(command[-1]).read_text()))
        return _cell_playing(plays[len(cells) - 1])(command, check)
    return run, cells


def test_a_refused_take_is_recorded_again_and_the_next_is_kept(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                                               capsys: pytest.CaptureFixture[str]) -> None:
    """The referee first saw the marble after it had left the start: no game judged, and a user had to run it again."""
    run, cells = _takes([], [STARTED, GOAL])
    monkeypatch.setattr(record_demonstrations.subprocess, 'run', run)
    out = tmp_path / 'bags'
    out.mkdir()
    bag = record_demonstrations.record_until_kept('maze', out, seed=2, duration_s=None,
                                                  layout='maze/layouts/serpentine.yaml', attempts=3)
    assert bag == out / 'demo_2' and (bag / 'metadata.yaml').is_file()
    assert len(cells) == 2
    assert 'game events: none); ' in capsys.readouterr().out


def test_a_seed_refused_at_every_attempt_ends_the_script_saying_why(tmp_path: Path,
                                                                   monkeypatch: pytest.MonkeyPatch) -> None:
    run, cells = _takes([STARTED, ABORTED], [STARTED, ABORTED])
    monkeypatch.setattr(record_demonstrations.subprocess, 'run', run)
    out = tmp_path / 'bags'
    out.mkdir()
    with pytest.raises(SystemExit, match=r'game events: started, aborted\); .* not kept \(after 2 attempt\(s\)\)$'):
        record_demonstrations.record_until_kept('maze', out, seed=1, duration_s=None,
                                                layout='maze/layouts/serpentine.yaml', attempts=2)
    assert len(cells) == 2 and list(out.iterdir()) == []


def test_a_maze_game_waits_for_every_node_a_take_is_lost_without(tmp_path: Path,
                                                                  monkeypatch: pytest.MonkeyPatch) -> None:
    run, cells = _takes([STARTED, GOAL])
    monkeypatch.setattr(record_demonstrations.subprocess, 'run', run)
    out = tmp_path / 'bags'
    out.mkdir()
    record_demonstrations.record('maze', out, _take(tmp_path))
    nodes = {node['name']: node for node in cells[0]['nodes']}
    awaited = nodes['maze_sim']['parameters']['await_nodes']
    assert {'bag_record', 'referee', 'blob_tracker', 'maze_driver'} <= set(awaited) <= set(nodes)


@pytest.mark.parametrize(('task', 'kinds', 'kept'), [
    ('maze', [STARTED, GOAL], True),
    ('maze', [STARTED], False),                            # the cell stopped mid-game
    ('maze', [], False),
    ('hockey', [STARTED, GameEventKind.SERVED, GameEventKind.ENDED], True),
    ('hockey', [STARTED, GameEventKind.SERVED], False),    # no game played to the whistle
])
def test_a_take_is_a_demonstration_only_if_played_out(task: str, kinds: list[GameEventKind], kept: bool) -> None:
    events = [GameEvent(stamp_ns=i, game=1, kind=kind) for i, kind in enumerate(kinds)]
    assert (record_demonstrations.refusal(task, events) is None) == kept
