"""The referee that judges from observations: what it calls a start, a goal, a fall, a stuck marble, and what it does not."""

from __future__ import annotations

import math
from collections.abc import Callable

import pytest

from lfo_msgs_py.values import GameEvent, GameEventKind, ObjectState
from lfo_primitives_ros.maze.layout import load_layout
from lfo_primitives_ros.maze.referee import MazeReferee, Phase, RefereeParams
from support.ros_graph import REPO_ROOT

LAYOUT = load_layout(REPO_ROOT / 'config' / 'maze' / 'layouts' / 'serpentine.yaml')
K = GameEventKind
S = 1_000_000_000
TOP = LAYOUT.start[1]  # the top lane's path, along the top wall
HOLE = LAYOUT.holes[1]  # in the top lane, away from the top wall


class Cell:
    """What a real cell gives the referee: sightings at 60 Hz (when the camera sees the marble), joint states at 240 Hz."""

    def __init__(self, params: RefereeParams | None = None, *, latency_s: float = 0.0) -> None:
        self.referee = MazeReferee(LAYOUT, params or RefereeParams())
        self.t = 0.0
        self.events: list[GameEvent] = []
        self.period = 0
        self.latency_periods = round(latency_s * 240)
        """Vision's lag: a camera frame's sighting arrives this much after the joint states of its time."""

    def run(self, seconds: float, where: Callable[[float], tuple[float, float]] | tuple[float, float] | None, *,
            every: int = 4) -> None:
        """``seconds`` of play; the marble where ``where`` puts it (a point, a function of time, None: unseen).

        Seen in every ``every``-th board period (4: each 60 Hz camera frame); reported ``latency_s`` late.
        """
        for _ in range(round(seconds * 240)):
            self.period += 1
            self.t = self.period / 240
            self.events += self.referee.on_time(round(self.t * S))
            taken = self.t - self.latency_periods / 240
            if self.period % every == 0 and where is not None:
                x, y = where(taken) if callable(where) else where
                vx, vy = ((where(taken + 1e-3)[i] - (x, y)[i]) / 1e-3 for i in (0, 1)) if callable(where) else (0.0, 0.0)
                self.events += self.referee.on_sighting(sighting(round(taken * S), x, y, vx=vx, vy=vy))

    def kinds(self) -> list[GameEventKind]:
        return [e.kind for e in self.events]

    def started(self) -> float:
        """A game begun: the marble put at the start and left there a moment."""
        self.run(0.5, LAYOUT.start)
        assert self.kinds() == [K.STARTED]
        return self.t


def sighting(stamp_ns: int, x: float, y: float, *, frame_id: str = 'board', vx: float = 0.0,
             vy: float = 0.0) -> ObjectState:
    return ObjectState(stamp_ns=stamp_ns, frame_id=frame_id, object_name='marble', x=x, y=y, vx=vx, vy=vy)


def rolling(t0: float, x0: float, speed: float = 0.05) -> Callable[[float], tuple[float, float]]:
    """Along the top lane to the right from x0 at t0."""
    return lambda t: (x0 + speed * (t - t0), TOP)


def test_a_game_starts_when_the_marble_rests_at_the_start_and_ends_in_the_goal() -> None:
    cell = Cell()
    cell.run(1.0, None)  # nothing on the board yet
    cell.run(0.5, (0.0, TOP))  # a marble resting elsewhere starts nothing
    assert cell.events == []
    cell.run(0.5, LAYOUT.start)
    [started] = cell.events
    assert started.kind is K.STARTED and started.game == 1
    assert started.stamp_ns == pytest.approx(1.5 * S + 4 / 240 * S, abs=S / 60)  # the first sighting there
    goal = LAYOUT.goal
    cell.run(0.5, lambda t: (goal.x - 0.02 + 0.02 * (cell.t - 2.0) / 0.5, goal.y))
    assert cell.kinds() == [K.STARTED, K.GOAL]
    assert cell.referee.phase is Phase.WAITING


def test_a_marble_grazing_the_goal_within_visions_error_is_not_in_it_and_one_vanishing_into_it_is() -> None:
    cell = Cell()
    cell.started()
    goal = LAYOUT.goal
    cell.run(0.5, lambda t: (goal.x - 0.02 + 0.08 * (t - 0.5), goal.y + goal.radius - 0.0005))  # along its edge
    assert cell.kinds() == [K.STARTED]
    cell.run(0.1, (goal.x - goal.radius - 0.002, goal.y))
    last_seen = cell.t - (cell.period % 4) / 240
    cell.run(0.5, None)  # it dropped into the goal
    assert cell.kinds() == [K.STARTED, K.GOAL] and cell.events[-1].stamp_ns == round(last_seen * S)


def test_a_marble_lost_for_a_few_frames_is_no_fall_even_over_a_hole_nor_is_one_occluded_elsewhere() -> None:
    cell = Cell()
    cell.started()
    near_hole = (HOLE.x, HOLE.y + HOLE.radius + 0.002)  # inside the hole's footprint, not in it
    cell.run(0.2, near_hole)
    cell.run(0.2, None)  # a few frames missed
    cell.run(0.5, near_hole)
    t = cell.t
    cell.run(2.0, rolling(t, -0.05))
    cell.run(0.45, None)  # a hand over the board
    cell.run(1.0, rolling(t, -0.05))
    assert cell.kinds() == [K.STARTED]


def test_a_marble_vanishing_in_a_hole_fell_and_a_hand_putting_it_back_resumes_the_game_there() -> None:
    cell = Cell()
    cell.started()
    cell.run(0.5, lambda t: (HOLE.x, HOLE.y + 0.02 - 0.03 * (cell.t - 0.5)))  # rolling towards the hole
    last_seen = cell.t - (cell.period % 4) / 240
    cell.run(0.25, None)
    assert cell.kinds() == [K.STARTED], 'judged before it was certain'
    cell.run(1.75, None)  # in the hand
    fell = cell.events[1]
    assert cell.kinds() == [K.STARTED, K.FELL] and fell.stamp_ns == round(last_seen * S)
    assert math.dist((fell.x, fell.y), (HOLE.x, HOLE.y)) < HOLE.radius + 0.004
    back = (HOLE.x + 0.03, TOP)
    cell.run(0.5, back)
    resumed = cell.events[2]
    assert cell.kinds() == [K.STARTED, K.FELL, K.RESUMED] and (resumed.x, resumed.y) == back
    assert resumed.stamp_ns == pytest.approx((3.0 + 4 / 240) * S, abs=S / 60)  # where and when it reappeared
    assert cell.referee.progress.progress == pytest.approx(back[0] - LAYOUT.start[0], abs=1e-3)


def test_a_marble_put_back_rolling_resumes_where_it_reappeared_and_may_roll_straight_into_the_goal() -> None:
    cell = Cell()
    cell.started()
    cell.run(0.2, (HOLE.x, HOLE.y + HOLE.radius))
    cell.run(2.0, None)  # fell, and in the hand
    goal = LAYOUT.goal
    back_at = cell.t
    cell.run(0.4, lambda t: (goal.x - goal.radius - 0.01 + 0.05 * (t - back_at), goal.y))  # put down rolling
    assert cell.kinds() == [K.STARTED, K.FELL, K.RESUMED, K.GOAL]
    resumed, goal_event = cell.events[2:]
    assert resumed.x == pytest.approx(goal.x - goal.radius - 0.01, abs=0.001)
    assert (goal_event.stamp_ns - resumed.stamp_ns) / S == pytest.approx(0.2, abs=1 / 30)  # when it rolled in


def test_a_stuck_marble_a_hand_takes_beside_a_hole_was_stuck_not_fallen() -> None:
    cell = Cell(RefereeParams(stuck_timeout_s=2.0))
    cell.started()
    beside = (HOLE.x, HOLE.y + HOLE.radius + 0.002)
    cell.run(2.0 - 1 / 240, beside)  # not quite stuck when the hand takes it
    cell.run(1.0, None)
    assert cell.kinds() == [K.STARTED, K.STUCK]


def test_late_sightings_are_no_dropout_and_frames_lost_before_a_fall_still_show_where_it_went() -> None:
    late = Cell(RefereeParams(stuck_timeout_s=2.0), latency_s=0.5)  # vision half a second behind the board
    late.run(1.0, LAYOUT.start)
    late.run(1.0, (HOLE.x, HOLE.y + HOLE.radius + 0.002))  # beside the hole, seen late all the while
    assert late.kinds() == [K.STARTED]
    late.run(1.5, (HOLE.x, HOLE.y + HOLE.radius + 0.002))
    [_, stuck] = late.events
    assert stuck.kind is K.STUCK  # judged in the sightings' time: 2 s after the last progress they showed
    assert stuck.stamp_ns == pytest.approx(late.events[0].stamp_ns + (1.0 + 2.0) * S, abs=S / 30)

    for carry_s, judged in ((RefereeParams().carry_s, [K.STARTED, K.FELL]), (0.001, [K.STARTED])):
        busy = Cell(RefereeParams(carry_s=carry_s))
        t0 = busy.started()
        # Seen at 20 Hz (two frames in three lost), last 14 mm from the hole's centre, 2.5 mm outside its footprint.
        busy.run(0.2, lambda t, t0=t0: (HOLE.x, HOLE.y + 0.03 - 0.08 * (t - t0)), every=12)
        busy.run(0.5, None)
        assert busy.kinds() == judged


def test_a_marble_picked_up_and_put_back_elsewhere_is_no_fall_and_play_goes_on_from_there() -> None:
    cell = Cell(RefereeParams(stuck_timeout_s=2.0))
    cell.started()
    cell.run(1.0, rolling(cell.t, LAYOUT.start[0]))
    cell.run(1.5, None)  # picked up: long enough to count as stuck, had it been on the board
    ahead = (0.05, TOP)
    cell.run(1.5, ahead)
    assert cell.kinds() == [K.STARTED]
    assert cell.referee.progress.progress == pytest.approx(ahead[0] - LAYOUT.start[0], abs=1e-3)
    cell.run(1.0, ahead)  # now it is stuck there: 2 s since it was put back
    assert cell.kinds() == [K.STARTED, K.STUCK]
    assert cell.events[-1].stamp_ns == pytest.approx((3.0 + 4 / 240 + 2.0) * S, abs=S / 120)  # from its first sighting


def test_a_vision_restart_judges_nothing_and_tracking_goes_on_where_it_finds_the_marble() -> None:
    cell = Cell(RefereeParams(stuck_timeout_s=3.0))
    t = cell.started()
    cell.run(1.0, rolling(t, LAYOUT.start[0], speed=0.03))
    cell.run(4.0, None)  # blob_tracker restarting: no sightings, the joint states go on
    cell.run(1.0, rolling(t, LAYOUT.start[0], speed=0.03))  # found again, further on
    assert cell.kinds() == [K.STARTED]
    assert cell.referee.progress.progress == pytest.approx(0.03 * (cell.t - t), abs=2e-3)


def test_a_stuck_marble_is_judged_on_time_and_a_hand_moving_it_on_resumes_play() -> None:
    cell = Cell(RefereeParams(stuck_timeout_s=2.0))
    t = cell.started()
    corner = (LAYOUT.path.points[1][0], TOP)
    cell.run(2.0, lambda now: (min(corner[0], LAYOUT.start[0] + 0.25 * (now - t)), TOP))  # into the corner at 1.5 s
    cell.run(1.2, corner)
    [_, stuck] = cell.events
    assert stuck.kind is K.STUCK and stuck.stamp_ns == pytest.approx(3.5 * S, abs=S / 30)  # 2 s after it last moved on
    cell.run(0.5, (corner[0], corner[1] + 0.0005))  # still there: play waits
    assert cell.kinds() == [K.STARTED, K.STUCK]
    cell.run(0.5, (corner[0], corner[1] - 0.02))  # nudged down the right wall by a finger, never off the board
    assert cell.kinds() == [K.STARTED, K.STUCK, K.RESUMED]


def test_bad_sightings_are_counted_and_never_judged() -> None:
    cell = Cell()
    cell.started()
    referee = cell.referee
    stamp = round((cell.t + 0.01) * S)
    goal = LAYOUT.goal
    bad = [sighting(stamp, math.nan, TOP), sighting(stamp, goal.x, goal.y, vx=math.inf),
           sighting(stamp, goal.x, goal.y, frame_id='camera_optical_frame'),
           sighting(round((cell.t - 0.1) * S), goal.x, goal.y)]  # older than the last
    assert [referee.on_sighting(s) for s in bad] == [[], [], [], []]
    assert referee.rejected == {'not_finite': 2, 'wrong_frame': 1, 'out_of_order': 1}
    assert referee.phase is Phase.PLAYING and referee.sightings == 30


def test_a_marble_put_back_at_the_start_begins_a_new_game_and_a_long_one_is_aborted() -> None:
    cell = Cell(RefereeParams(max_game_s=5.0, stuck_timeout_s=100.0))
    t = cell.started()
    cell.run(1.0, rolling(t, LAYOUT.start[0]))
    cell.run(1.0, None)
    cell.run(0.5, LAYOUT.start)  # the person starts over
    assert cell.kinds() == [K.STARTED, K.ABORTED, K.STARTED] and cell.events[-1].game == 2
    cell.run(6.0, (0.0, TOP))
    assert cell.kinds()[-1] is K.ABORTED and cell.events[-1].stamp_ns - cell.events[2].stamp_ns == pytest.approx(
        5.0 * S, abs=S / 120)


def test_parameters_that_cannot_judge_are_refused() -> None:
    with pytest.raises(ValueError, match='vanish_s'):
        RefereeParams(vanish_s=1.0, lost_after_s=0.5)
    with pytest.raises(ValueError, match='rest_s'):
        RefereeParams(rest_s=math.nan)
