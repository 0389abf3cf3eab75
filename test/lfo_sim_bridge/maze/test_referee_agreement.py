"""The referee judging from the simulated camera agrees with the simulator's ground truth, and the check can tell when not."""

from __future__ import annotations

from lfo_msgs_py.values import GameEvent, GameEventKind
from lfo_primitives_ros.maze.layout import load_layout
from lfo_primitives_ros.maze.referee import RefereeParams
from lfo_sim_bridge.maze.cell import CellParams
from lfo_sim_bridge.maze.game import HandParams
from lfo_sim_bridge.maze.physics import MarbleParams
from lfo_sim_bridge.maze.referee_agreement import GameSetup, JudgedGame, judge_game, match
from lfo_vision.config import load_tracker_params
from support.ros_graph import REPO_ROOT

CONFIG = REPO_ROOT / 'config' / 'maze'
K = GameEventKind


def test_every_goal_fall_and_stuck_marble_the_simulator_judged_is_judged_from_the_camera_and_nothing_else() -> None:
    rules = RefereeParams(stuck_timeout_s=5.0)  # maze_referee_agreement's board: a noisy one, a strict timeout
    cell = CellParams(marble=MarbleParams(acceleration_noise=2.0), referee=rules,
                      hand=HandParams(time_s=2.0, short_of_goal=True))
    layout, tracker = load_layout(CONFIG / 'layouts' / 'serpentine.yaml'), load_tracker_params(CONFIG / 'vision.yaml')
    # The careful player: on the noisy board its slow rolls get stuck as well as fall (the quick one only falls).
    games = [judge_game(GameSetup(layout=layout, seed=seed, cell=cell, referee=rules, tracker=tracker, plan='careful'))
             for seed in (13, 33)]
    agreement = match(games, tolerance_s=0.2)
    assert agreement.truth[K.FELL] >= 2 and agreement.truth[K.STUCK] >= 2 and agreement.truth[K.GOAL] == 2
    assert agreement.holds, '\n'.join([agreement.table(), *agreement.misses])
    assert max(agreement.max_dt_s.values()) <= 0.2


def _event(t: float, kind: GameEventKind) -> GameEvent:
    return GameEvent(stamp_ns=round(t * 1e9), game=1, kind=kind)


def test_a_late_a_missed_or_an_extra_event_breaks_the_agreement() -> None:
    truth = [_event(0.0, K.STARTED), _event(5.0, K.FELL), _event(7.0, K.RESUMED), _event(20.0, K.GOAL)]
    assert match([JudgedGame(truth=truth, judged=truth, frames=0, rejected=0)], tolerance_s=0.2).holds
    late = [*truth[:1], _event(5.3, K.FELL), *truth[2:]]
    extra = [*truth, _event(9.0, K.STUCK)]
    for judged, why in ((late, 'fell at 5.000 s not judged (nearest +0.300 s)'), (truth[:1] + truth[2:], 'fell at 5.000'),
                        (extra, 'extra stuck at 9.000 s')):
        agreement = match([JudgedGame(truth=truth, judged=judged, frames=0, rejected=0)], tolerance_s=0.2)
        assert not agreement.holds and any(why in miss for miss in agreement.misses), agreement.misses

