"""The hockey cell's table of games: goals for and against from the referee, the robot's shots, their accuracy, its saves."""

from __future__ import annotations

from lfo_msgs_py.values import ActivePrimitive, GameEvent, GameEventKind, ObjectState
from lfo_primitives_ros.hockey.report import HockeyReport
from lfo_primitives_ros.hockey.table import load_table
from support.ros_graph import REPO_ROOT

TABLE = load_table(REPO_ROOT / 'config' / 'hockey' / 'table.yaml')
K = GameEventKind
S = 1_000_000_000
LINE = TABLE.length / 2


class Play:
    """A report fed as game_report feeds it: the referee's events, the agent's decisions, the puck at 60 Hz."""

    def __init__(self) -> None:
        self.report = HockeyReport(TABLE)
        self.t = 0.0
        self.rows: list[str] = []
        self.sequence = 0

    def event(self, kind: GameEventKind, x: float = 0.0, y: float = 0.0, detail: str = '', game: int = 1) -> None:
        row = self.report.on_event(GameEvent(stamp_ns=round(self.t * S), game=game, kind=kind, x=x, y=y, detail=detail))
        if row is not None:
            self.rows.append(row)

    def decide(self, kind: str) -> None:
        self.sequence += 1
        self.report.on_decision(ActivePrimitive(stamp_ns=round(self.t * S), sequence=self.sequence, kind=kind))

    def slide(self, x: float, y: float, vx: float, vy: float, seconds: float) -> None:
        for _ in range(round(seconds * 60)):
            self.t += 1 / 60
            self.report.on_sighting(ObjectState(stamp_ns=round(self.t * S), frame_id='table', object_name='puck',
                                                x=x, y=y, vx=vx, vy=vy))
            x, y = x + vx / 60, y + vy / 60


def test_a_game_row_counts_goals_shots_by_kind_on_target_and_saves_from_what_the_cell_saw() -> None:
    play = Play()
    play.event(K.STARTED)
    play.event(K.SERVED, -0.624, 0.0)
    play.decide('straight_shot')
    play.slide(-0.6, 0.0, 2.5, 0.05, 0.7)  # at the person's goal mouth
    play.event(K.GOAL, LINE, 0.03, 'robot scored: robot 1 - person 0; person serves')
    play.decide('defend_goal')
    play.slide(0.6, 0.0, -2.0, 0.0, 0.6)  # the person's shot at the robot's goal ...
    play.slide(-0.6, 0.0, 1.0, 0.3, 0.3)  # ... turned back by the robot: a save, and no shot (it was defending)
    play.decide('bank_shot')
    play.slide(-0.5, 0.2, 0.5, 2.0, 0.1)  # slowly across: a bank shot that will not reach the mouth
    play.slide(-0.45, 0.4, 1.5, -0.8, 0.8)
    play.event(K.ENDED, detail='full time: robot 1 - person 0')
    header, row = play.rows[0].splitlines()
    assert header.split() == ['game', 'time', '(s)', 'for', 'against', 'straight', 'bank', 'on', 'target', 'saves']
    record = play.report.records[0]
    assert (record.goals_for, record.goals_against, record.on_target, record.saves) == (1, 0, 1, 1)
    assert record.shots == {'straight_shot': 1, 'bank_shot': 1}
    assert row.split() == ['1', f'{record.time_s:.2f}', '1', '0', '1', '1', '1', '1']


def test_a_person_goal_is_against_and_a_shot_that_scores_is_on_target_whatever_was_predicted() -> None:
    play = Play()
    play.event(K.STARTED)
    play.event(K.GOAL, -LINE, 0.0, 'person scored: robot 0 - person 1; robot serves')
    play.decide('straight_shot')
    play.slide(-0.6, 0.4, 2.0, 0.0, 0.2)  # still on its own half, aimed at the rim: it went in all the same
    play.event(K.GOAL, LINE, 0.1, 'robot scored: robot 1 - person 1; person serves')
    play.event(K.ENDED)
    [record] = play.report.records
    assert (record.goals_for, record.goals_against, record.on_target) == (1, 1, 1)


def test_totals_sum_the_games_with_the_goal_difference_and_play_before_a_start_is_not_counted() -> None:
    play = Play()
    play.decide('straight_shot')
    play.slide(-0.6, 0.0, 2.5, 0.0, 0.5)  # no game yet
    play.event(K.GOAL, LINE, 0.0, game=0)
    for game in (1, 2):
        play.event(K.STARTED, game=game)
        play.event(K.GOAL, -LINE, 0.0, game=game)
        play.event(K.ENDED, game=game)
    assert play.report.finished == 2
    assert [r.goals_against for r in play.report.records] == [1, 1] and play.report.records[0].shots == {}
    total = play.report.totals()
    assert total.split()[:4] == ['total', f'{sum(r.time_s for r in play.report.records):.2f}', '0', '2']
    assert total.endswith('goal difference -2 in 2 games')
    assert len(play.report.table().splitlines()) == 4  # header, two rows, totals


def test_one_decision_makes_one_shot_at_most_and_a_hit_that_stays_on_the_robots_half_is_none() -> None:
    play = Play()
    play.event(K.STARTED)
    play.decide('bank_shot')
    play.slide(-0.7, 0.0, 0.6, 0.0, 0.2)  # jostled under the paddle: hit on, and on, never leaving the robot's half
    play.slide(-0.6, 0.0, 1.2, 0.0, 0.1)
    assert play.report._watch.shots == {}
    play.slide(-0.5, 0.0, 2.0, 0.5, 0.6)  # away over the centre line: the decision's shot
    play.slide(0.7, 0.3, 2.5, 0.0, 0.1)  # hit on by nobody the robot commands: still the one shot
    play.event(K.ENDED)
    assert play.report.records[0].shots == {'bank_shot': 1}
