"""Primitive recognition: the shipped demonstrations segment into what the demonstrator intended."""

from __future__ import annotations

import sqlite3
from pathlib import Path

import pytest

from lfo_msgs_py.values import BoardTilt, GameEvent, GameEventKind, ObjectState, PrimitiveInstance
from lfo_primitives_ros.bags.store import BagRecorder
from lfo_primitives_ros.framework.database import PrimitiveDatabase
from lfo_primitives_ros.framework.segments import Segment, agreement, labelled_segments
from lfo_primitives_ros.maze.recognition import MazeRecognizer, PlayObserver
from lfo_primitives_ros.maze.task import KINDS, SUB_GOAL_KEYS, ContactParams, Observation
from lfo_primitives_ros.nodes import recognize_demonstrations as recognize
from lfo_sim_bridge.maze.play import play_demonstration
from support.primitives import BAGS, ENVIRONMENTS, LAYOUT, LAYOUT_FILE, NARROW_BAGS, recognised


@pytest.mark.parametrize(('layout', 'bags'), [('serpentine', BAGS), ('narrow', NARROW_BAGS)])
def test_the_three_bags_hold_all_five_primitives_as_the_demonstrator_intended_them(layout: str, bags: list[Path]) -> None:
    instances = [i for bag in bags for i in recognised(bag, layout).instances]
    assert {i.kind for i in instances} == set(KINDS)
    matched = total = 0
    for bag in bags:
        result = recognised(bag, layout).agreement(tolerance_s=0.2)
        matched += result.matched
        total += max(result.recognised, result.labelled)
        # A game begins at rest in the start corner (a frame taken before the start, delivered after it, began a
        # bogus 0.18 s roll_to_corner into it).
        assert recognised(bag, layout).instances[0].kind == 'leave_corner', bag
    assert matched / total >= 0.9, f'{matched} of {total} instances agree with the intent labels'


def test_an_instance_is_a_data_point_with_its_start_state_outcome_and_source() -> None:
    for instance in recognised(BAGS[0]).instances:
        assert len(instance.start_state) == 6
        via = ('via_x', 'via_y') if instance.kind == 'guide' else ()
        assert set(instance.sub_goal) == {*SUB_GOAL_KEYS[instance.kind], *via}
        assert instance.source == str(BAGS[0]) and instance.game == 1
        assert instance.end_ns > instance.start_ns
    corners = [i for i in recognised(BAGS[0]).instances if i.kind == 'roll_to_corner']
    for corner in corners:  # its outcome is a corner of the maze: touching two walls
        assert LAYOUT.clearance(corner.sub_goal['x'], corner.sub_goal['y']) < LAYOUT.marble_radius + 0.002


def test_ten_simulated_games_segment_within_the_tolerance_on_ground_truth() -> None:
    """Independent of vision: the segmentation itself, over games the bags do not contain."""
    matched = total = 0
    for seed in range(11, 21):
        game = play_demonstration(LAYOUT, seed=seed)
        recognizer = MazeRecognizer(LAYOUT, ContactParams(), source='sim')
        recognizer.start(1)
        found: list[PrimitiveInstance] = []
        for f in game.frames:
            found += recognizer.feed(Observation(f.stamp_ns, f.x, f.y, f.vx, f.vy, *f.tilt))
        found += recognizer.finish()
        labels = labelled_segments([(round(i.time_s * 1e9), i.kind) for i in game.intents], game.events[-1].stamp_ns)
        result = agreement([Segment(i.kind, i.start_ns, i.end_ns) for i in found], labels, tolerance_s=0.2)
        matched += result.matched
        total += max(result.recognised, result.labelled)
    assert matched / total >= 0.9


def _observer() -> PlayObserver:
    return PlayObserver(MazeRecognizer(LAYOUT, ContactParams(), source='test'))


def _marble(t: float, x: float, y: float, vx: float = 0.0, vy: float = 0.0) -> ObjectState:
    return ObjectState(stamp_ns=round(t * 1e9), frame_id='board', object_name='marble', x=x, y=y, vx=vx, vy=vy)


def _tilt(t: float) -> BoardTilt:
    return BoardTilt(stamp_ns=round(t * 1e9), x=0.0, y=0.0)


def _free_roll(observer: PlayObserver, *, start: float = 0.0) -> list[PrimitiveInstance]:
    """A second of rolling along the middle lane, touching nothing."""
    found = []
    for i in range(60):
        t = start + i / 60
        observer.on_tilt(_tilt(t))
        found += observer.on_marble(_marble(t, -0.03 + 0.03 * (t - start), 0.0, 0.03, 0.0))
    return found


def _game_event(t: float, kind: GameEventKind) -> GameEvent:
    return GameEvent(stamp_ns=round(t * 1e9), game=1, kind=kind)


def test_an_instance_cut_short_by_a_fall_is_not_stored() -> None:
    finished = _observer()
    finished.on_game_event(_game_event(0.0, GameEventKind.STARTED))
    assert _free_roll(finished) == []
    assert [i.kind for i in finished.on_game_event(_game_event(1.0, GameEventKind.GOAL))] == ['guide']

    fell = _observer()
    fell.on_game_event(_game_event(0.0, GameEventKind.STARTED))
    _free_roll(fell)
    fell.on_game_event(_game_event(1.0, GameEventKind.FELL))
    assert fell.on_game_event(_game_event(1.0, GameEventKind.GOAL)) == []


def test_observations_outside_a_game_are_ignored() -> None:
    observer = _observer()
    assert _free_roll(observer) == []
    assert observer.on_game_event(_game_event(1.0, GameEventKind.GOAL)) == []
    observer.on_game_event(_game_event(2.0, GameEventKind.STARTED))
    _free_roll(observer, start=2.0)
    assert [i.kind for i in observer.on_game_event(_game_event(3.0, GameEventKind.GOAL))] == ['guide']


def test_the_command_writes_every_instance_to_the_database(tmp_path: Path, capsys) -> None:
    database = tmp_path / 'observed.db'
    assert recognize.main([*map(str, BAGS), '--database', str(database)]) == 0
    table = capsys.readouterr().out
    assert all(bag.name in table for bag in BAGS)
    assert "built for 'serpentine.yaml' (sha256" in table
    with PrimitiveDatabase(database) as db:
        assert db.count() == sum(len(recognised(bag).instances) for bag in BAGS)
        assert db.environment == ENVIRONMENTS['maze']  # the installed layout is the repository's
    assert recognize.main([str(BAGS[0]), '--database', str(database), '--replace']) == 0
    with PrimitiveDatabase(database) as db:
        assert db.count() == len(recognised(BAGS[0]).instances)
    # Adding the bags recognised on another layout (here: the same maze renamed) to it is refused, storing nothing.
    moved = tmp_path / 'moved.yaml'
    moved.write_text(LAYOUT_FILE.read_text().replace('name: serpentine', 'name: moved'))
    assert recognize.main([str(BAGS[1]), '--database', str(database), '--layout', str(moved)]) == 2
    assert "was built for 'serpentine.yaml'" in (err := capsys.readouterr().err) and "not for 'moved.yaml'" in err
    with PrimitiveDatabase(database) as db:
        assert db.count() == len(recognised(BAGS[0]).instances)


def test_a_bag_of_something_else_is_refused_by_name_and_nothing_is_stored(tmp_path: Path, capsys) -> None:
    foreign = tmp_path / 'chatter'
    recorder = BagRecorder(foreign)
    recorder.write('/chatter', 'std_msgs/msg/String', 1, b'\x00\x01\x00\x00\x05\x00\x00\x00hello\x00')
    recorder.close()
    database = tmp_path / 'observed.db'
    assert recognize.main([str(BAGS[0]), str(foreign), '--database', str(database)]) == 2
    error = capsys.readouterr().err
    assert str(foreign) in error and 'not a recording of a maze cell' in error
    assert not database.exists()


def test_a_database_that_is_not_a_primitive_database_is_refused(tmp_path: Path, capsys) -> None:
    other = tmp_path / 'other.db'
    sqlite3.connect(other).execute('CREATE TABLE t (x)').connection.commit()
    assert recognize.main([str(BAGS[0]), '--database', str(other)]) == 2
    assert 'not a primitive database' in capsys.readouterr().err


def test_without_a_referee_all_play_is_one_game() -> None:
    observer = PlayObserver(MazeRecognizer(LAYOUT, ContactParams(), source='live'), follow_games=False)
    assert observer.on_game_event(_game_event(0.0, GameEventKind.GOAL)) == []  # events are not followed
    observer.on_tilt(_tilt(0.0))
    x, y = LAYOUT.start
    found = []
    for i in range(120):
        t = i / 60
        observer.on_tilt(_tilt(t))
        found += observer.on_marble(_marble(t, x + max(0.0, t - 0.5) * 0.04, y, 0.04 if t > 0.5 else 0.0))
    assert [(i.kind, i.game) for i in found] == [('leave_corner', 1)]


def test_a_game_begins_at_its_start_not_with_frames_stamped_before_it_that_come_later() -> None:
    """The referee dates a start back to the first sighting at rest (rest_s), so the frames from then on came
    before the event; a frame taken before it (the marble still being put down) may come after it. Fed to
    recognition, such a frame began a bogus 0.18 s roll_to_corner into the start corner."""
    observer = _observer()
    x, y = LAYOUT.start
    found: list[PrimitiveInstance] = []

    def frame(t: float, *, moving: bool = False) -> None:
        observer.on_tilt(_tilt(t))
        rolled = max(0.0, t - 1.5) * 0.04
        found.extend(observer.on_marble(_marble(t, x + rolled, y, 0.05 if moving else (0.04 if rolled else 0.0))))

    for i in range(7):  # seen at rest at the start from 1.0 s: the referee's start, judged 0.1 s later
        frame(1.0 + i / 60)
    start = _game_event(1.0, GameEventKind.STARTED)
    found.extend(observer.on_game_event(start))
    frame(1.0 - 1 / 60, moving=True)  # taken while the hand put the marble down, delivered late
    for i in range(7, 120):  # at rest in the start corner, then out of it along the top wall
        frame(1.0 + i / 60)
    assert [(i.kind, i.start_ns) for i in found] == [('leave_corner', start.stamp_ns)]


def test_a_guide_goes_through_where_the_persons_way_bent() -> None:
    """A free roll up from (0, -0.02) to (0.01, 0) in half a second, then slowly along the lane to (0.1, 0): its via
    point is the bend, not where it was halfway in time (on the second leg), which would cut the corner."""
    recognizer = MazeRecognizer(LAYOUT, ContactParams(), source='test')
    recognizer.start(1)
    frames = [(0.5 * i / 30, 0.01 * i / 30, -0.02 + 0.02 * i / 30, 0.02, 0.04) for i in range(30)]
    frames += [(0.5 + 3.0 * i / 180, 0.01 + 0.09 * i / 180, 0.0, 0.03, 0.0) for i in range(181)]
    found = []
    for t, x, y, vx, vy in frames:
        found += recognizer.feed(Observation(round(t * 1e9), x, y, vx, vy, 0.0, 0.0))
    found += recognizer.finish()
    assert [i.kind for i in found] == ['guide']
    assert abs(found[0].sub_goal['via_x'] - 0.01) < 0.002 and abs(found[0].sub_goal['via_y']) < 0.002, found[0].sub_goal
