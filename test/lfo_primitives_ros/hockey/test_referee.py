"""The hockey referee that judges from what the camera saw: against the simulator's ground truth, and on scripted play."""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
import pytest

from lfo_msgs_py.config import resolve_config_path
from lfo_msgs_py.values import GameEvent, GameEventKind, ObjectState
from lfo_primitives_ros.hockey.referee import HockeyReferee, Phase, RefereeParams, referee_params, scorer_of
from lfo_primitives_ros.hockey.table import load_table
from lfo_sim_bridge.device_link import MemoryPeer
from lfo_sim_bridge.hockey.cell import SimulatedHockeyCell

TABLE = load_table(resolve_config_path('hockey/table.yaml'))
K = GameEventKind
S = 1_000_000_000
FRAME_S = 1 / 60
HIDDEN_X = -0.93
"""Near the robot's goal the arm hides the puck from the head camera (measured: the last sighting of a slow
puck going in was at x = -0.941); the played sequences hide it there, as the camera does."""


def sighting(stamp_ns: int, x: float, y: float, vx: float = 0.0, vy: float = 0.0, *, frame_id: str = 'table') -> ObjectState:
    return ObjectState(stamp_ns=stamp_ns, frame_id=frame_id, object_name='puck', x=x, y=y, vx=vx, vy=vy)


def played(seed: int, seconds: float, *, drop: float = 0.1, noise_m: float = 0.002) -> tuple[list[GameEvent], list[GameEvent]]:
    """The simulator's events and the referee's over ``seconds`` of the person playing the robot's still arm.

    The referee gets what a camera gives: a sighting per frame of the true puck while it is in play,
    with position noise, a fraction ``drop`` of the frames lost, none beyond ``HIDDEN_X``; the frames
    themselves are its clock.
    """
    peer = MemoryPeer()
    cell = SimulatedHockeyCell(TABLE, str(resolve_config_path('hockey/humanoid.urdf')), peer, camera=None, seed=seed)
    referee = HockeyReferee(TABLE, RefereeParams(game_s=10 * seconds))
    rng = np.random.default_rng(seed)
    truth: list[GameEvent] = []
    judged: list[GameEvent] = []
    while cell.time_s < seconds:
        events, snapshot = cell.step()
        peer.to_driver.clear()  # nobody drives the arm: the controller holds it where it is
        truth += events
        if snapshot is None:
            continue
        stamp = round(snapshot.time_s * S)
        judged += referee.on_time(stamp)
        puck = snapshot.puck
        if puck is not None and puck.x > HIDDEN_X and rng.random() >= drop:
            dx, dy = rng.normal(0.0, noise_m, 2)
            judged += referee.on_sighting(sighting(stamp, puck.x + dx, puck.y + dy, puck.vx, puck.vy))
    return truth, judged


def of(events: list[GameEvent], *kinds: GameEventKind) -> list[GameEvent]:
    return [e for e in events if e.kind in kinds]


def test_every_goal_of_played_games_is_found_with_its_scorer_within_a_few_frames_and_none_is_invented() -> None:
    truth, judged = played(1, 40.0)  # two goals, one a slow puck hidden over its last 3 cm; two re-serves after 15 s
    true_goals, goals = of(truth, K.GOAL), of(judged, K.GOAL)
    assert len(true_goals) >= 2, truth  # the person scores on a still arm: the check has goals to find
    assert len(goals) == len(true_goals), (true_goals, goals)
    for true, found in zip(true_goals, goals, strict=True):
        assert abs(found.stamp_ns - true.stamp_ns) <= 3 * FRAME_S * S, (true, found)
        assert scorer_of(found) == scorer_of(true) == true.detail.split()[0]
        assert found.detail.split(';')[0] == true.detail.split(';')[0]  # the same running score
    for kind in (K.STUCK, K.SERVED):  # the re-serves after 15 s on a half, and every serve
        assert len(of(judged, kind)) == len(of(truth, kind)), (kind, truth, judged)
        for true, found in zip(of(truth, kind), of(judged, kind), strict=True):
            assert abs(found.stamp_ns - true.stamp_ns) <= 3 * FRAME_S * S, (true, found)
    assert [e.kind for e in of(judged, K.STARTED)] == [K.STARTED]


Motion = Callable[[float], tuple[float, float, float, float]]
"""The puck's (x, y, vx, vy) at a time."""


class Camera:
    """Scripted play: the puck where ``where`` puts it at each 60 Hz frame (None: not seen), the frames the clock."""

    def __init__(self, params: RefereeParams | None = None) -> None:
        self.referee = HockeyReferee(TABLE, params or RefereeParams())
        self.frame = 0
        self.events: list[GameEvent] = []

    @property
    def t(self) -> float:
        return self.frame * FRAME_S

    def run(self, seconds: float, where: Motion | tuple[float, float] | None) -> None:
        for _ in range(round(seconds * 60)):
            self.frame += 1
            stamp = round(self.t * S)
            self.events += self.referee.on_time(stamp)
            if where is None:
                continue
            x, y, vx, vy = where(self.t) if callable(where) else (*where, 0.0, 0.0)
            self.events += self.referee.on_sighting(sighting(stamp, x, y, vx, vy))

    def kinds(self) -> list[GameEventKind]:
        return [e.kind for e in self.events]

    def served(self, at: tuple[float, float] = (0.624, 0.0)) -> None:
        self.run(0.5, None)
        self.run(0.2, at)
        assert self.kinds()[-2:] == [K.STARTED, K.SERVED] or self.kinds()[-1] == K.SERVED


def sliding(t0: float, x0: float, y0: float, vx: float, vy: float = 0.0) -> Motion:
    return lambda t: (x0 + vx * (t - t0), y0 + vy * (t - t0), vx, vy)


def test_a_game_starts_with_the_puck_put_down_at_rest_and_the_server_is_whose_half_it_is_on() -> None:
    camera = Camera()
    camera.run(1.0, None)
    assert camera.events == []
    camera.run(0.2, (-0.6, 0.1))
    started, served = camera.events
    assert (started.kind, served.kind) == (K.STARTED, K.SERVED) and started.game == served.game == 1
    assert started.stamp_ns == served.stamp_ns == round((1.0 + FRAME_S) * S)  # its first sighting there
    assert served.detail == 'robot serves' and started.detail == 'robot serves first'
    assert camera.referee.phase is Phase.PLAYING


def test_a_puck_through_the_persons_goal_mouth_is_the_robots_goal_stamped_when_it_crossed() -> None:
    camera = Camera()
    camera.served()
    t0 = camera.t
    line = TABLE.length / 2
    camera.run(0.2, sliding(t0, line - 0.5, 0.05, 2.0))  # seen up to 10 cm short of the line, then gone
    camera.run(1.0, None)
    [goal] = of(camera.events, K.GOAL)
    assert scorer_of(goal) == 'robot' and goal.detail == 'robot scored: robot 1 - person 0; person serves'
    assert goal.x == pytest.approx(line) and goal.y == pytest.approx(0.05)
    assert goal.stamp_ns == pytest.approx((t0 + 0.25) * S, abs=0.002 * S)
    camera.run(0.2, (0.624, 0.0))
    assert camera.kinds()[-1] is K.SERVED and camera.events[-1].detail == 'person serves'


def test_a_puck_found_again_as_at_rest_by_the_tracker_that_slides_in_is_a_goal_by_how_it_moved() -> None:
    camera = Camera()
    camera.served()
    t0 = camera.t
    camera.run(0.05, lambda t: (-0.88 - 1.4 * (t - t0), -0.1, 0.0, 0.0))  # the tracker's new track: no velocity yet
    camera.run(1.0, None)
    [goal] = of(camera.events, K.GOAL)
    assert scorer_of(goal) == 'person' and goal.stamp_ns == pytest.approx((t0 + 0.094 / 1.4) * S, abs=0.01 * S)


def test_a_puck_hidden_on_its_way_to_the_goal_that_comes_back_is_no_goal() -> None:
    camera = Camera()
    camera.served()
    t0 = camera.t
    camera.run(0.2, sliding(t0, -0.6, 0.0, -1.5))  # heading in, 5 cm short of the line
    camera.run(0.2, None)  # under the arm: blocked there
    camera.run(0.5, sliding(camera.t, -0.9, 0.0, 1.0))  # and comes back out
    assert of(camera.events, K.GOAL) == []
    assert camera.referee.phase is Phase.PLAYING


def test_a_puck_wide_of_the_mouth_that_vanishes_is_no_goal() -> None:
    camera = Camera()
    camera.served()
    camera.run(0.3, sliding(camera.t, -0.6, 0.3, -1.5))  # at the end rim, beside the goal
    camera.run(2.0, None)
    assert of(camera.events, K.GOAL) == []


def test_a_puck_put_back_in_play_after_vanishing_into_the_mouth_unseen_is_a_goal_judged_late() -> None:
    camera = Camera()
    camera.served()
    t0 = camera.t
    camera.run(0.5, sliding(t0, -0.8, 0.0, -0.15))  # a slow puck, last seen 10 cm short of the line
    camera.run(1.0, None)
    assert of(camera.events, K.GOAL) == []  # not yet: it may be under the arm
    camera.run(0.2, (-0.624, 0.0))  # the robot's serve: it did go in
    goal, served = camera.events[-2:]
    assert goal.kind is K.GOAL and scorer_of(goal) == 'person' and goal.detail.endswith('(seen when put back); robot serves')
    assert served.kind is K.SERVED


def test_a_puck_seen_outside_the_rims_is_off_the_table_and_the_half_it_left_serves() -> None:
    camera = Camera()
    camera.served()
    camera.run(0.5, sliding(camera.t, 0.3, 0.3, 0.0, 1.0))
    [off] = of(camera.events, K.OFF_TABLE)
    assert off.detail == "left the person's half; person serves" and off.y > TABLE.width / 2


def test_a_single_sighting_off_the_table_or_in_a_goal_amid_play_is_visions_mistake_not_the_pucks() -> None:
    camera = Camera()
    camera.served()
    for wrong in ((-1.10, 0.53), (-1.0, 0.0)):  # beyond the robot's corner (seen so in a live game), in its goal
        camera.run(0.5, sliding(camera.t, -0.3, 0.0, -0.2))
        t0 = camera.t
        camera.run(1 / 60, lambda t, wrong=wrong: (*wrong, 0.0, 0.0))
        camera.run(0.5, sliding(t0, -0.3 - 0.2 * (t0 - camera.t), 0.0, -0.2))
    assert [e.kind for e in camera.events] == [K.STARTED, K.SERVED]


def test_a_puck_kept_on_one_half_for_15_s_is_re_served_by_the_other_player() -> None:
    camera = Camera()
    camera.served((-0.624, 0.0))
    camera.run(10.0, (-0.5, 0.2))
    camera.run(5.5, None)  # hidden under the arm: the half's clock runs on
    [stuck] = of(camera.events, K.STUCK)
    assert stuck.detail == "on the robot's half for 15 s; person serves"
    assert stuck.stamp_ns == pytest.approx(camera.events[1].stamp_ns + 15 * S, abs=S / 60)


def test_a_game_ends_with_the_score_at_full_time_and_the_next_begins_with_the_next_serve() -> None:
    camera = Camera(RefereeParams(game_s=5.0))
    camera.served()
    camera.run(5.0, sliding(camera.t, 0.6, 0.0, -0.1))  # still in play at the whistle
    ended = camera.events[-1]
    assert ended.kind is K.ENDED and ended.detail == 'full time: robot 0 - person 0' and ended.game == 1
    assert ended.stamp_ns == camera.events[0].stamp_ns + 5 * S
    camera.run(1.0, (0.1, 0.0))  # the last game's puck at rest: no serve, it was never taken away
    assert camera.kinds()[-1] is K.ENDED
    camera.run(1.0, None)
    camera.run(0.2, (0.624, 0.0))
    started, served = camera.events[-2:]
    assert (started.kind, started.game, served.kind) == (K.STARTED, 2, K.SERVED)


def test_sightings_it_cannot_judge_are_counted_never_judged() -> None:
    referee = HockeyReferee(TABLE, RefereeParams())
    assert referee.on_sighting(sighting(S, 0.5, 0.0, frame_id='board')) == []
    assert referee.on_sighting(sighting(S, math.nan, 0.0)) == []
    referee.on_sighting(sighting(2 * S, 0.5, 0.0))
    assert referee.on_sighting(sighting(S, 0.5, 0.0)) == []
    assert referee.rejected == {'wrong_frame': 1, 'not_finite': 1, 'out_of_order': 1}
    assert referee.summary()['phase'] == 'waiting'


def test_parameters_come_from_a_nodes_values_and_nonsense_is_refused() -> None:
    assert referee_params({'game_s': 30.0, 'unrelated': 1}).game_s == 30.0
    with pytest.raises(ValueError, match='vanish_s'):
        RefereeParams(vanish_s=1.0, out_s=0.5)
    with pytest.raises(ValueError, match='rest_s'):
        RefereeParams(rest_s=0.0)
