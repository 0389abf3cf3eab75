"""The scripted person on the cell's physics: enough shots, mostly banks off the rim aimed at, a person's limits, labels."""

from __future__ import annotations

import itertools
import math
from collections import Counter
from dataclasses import dataclass

import numpy as np
import pytest

from lfo_msgs_py.config import resolve_config_path
from lfo_primitives_ros.hockey.table import load_table
from lfo_primitives_ros.hockey.task import KINDS
from lfo_sim_bridge.hockey.person import PersonParams, ScriptedPerson
from lfo_sim_bridge.hockey.physics import Contact, HockeyPhysics

PLAY_S = 30.0
SEEDS = (0, 1, 2)
"""Three games, not one: play is chaotic (one seed's minute gave 8 shots, another's 25), so a single game's
count says little about a person's rate; the three together do."""


@dataclass
class Play:
    person: ScriptedPerson
    contacts: list[Contact]
    hands: list[tuple[float, float, float, float, float, int]]
    out: Counter[str]


@pytest.fixture(scope='module')
def table():
    return load_table(resolve_config_path('hockey/table.yaml'))


def _play(table, seed: int) -> Play:
    """The person against an idle robot for PLAY_S of simulated time; a puck that leaves or dies on the
    robot's half is put back on the person's (nobody returns it)."""
    physics = HockeyPhysics(table, urdf=resolve_config_path('hockey/humanoid.urdf'), seed=seed)
    person = ScriptedPerson(table, seed=seed)
    rng = np.random.default_rng(seed)
    physics.place_puck(0.4, 0.1)
    contacts: list[Contact] = []
    hands = []
    out: Counter[str] = Counter()
    while physics.time_s < PLAY_S:
        hand = person.act(physics.time_s, physics.puck(), physics.person_paddle())
        hands.append((physics.time_s, hand.x, hand.y, hand.vx, hand.vy, person.knocked))
        physics.set_person_paddle_target(hand.x, hand.y, hand.vx, hand.vy)
        physics.step(0.001)
        contacts.extend(physics.contacts_since_last())
        puck = physics.puck()
        if abs(puck.x) > table.length / 2 or (puck.x < 0.0 and math.hypot(puck.vx, puck.vy) < 0.02):
            out['goal' if abs(puck.x) > table.length / 2 and abs(puck.y) < table.goal_width / 2 else 'other'] += 1
            physics.place_puck(0.4, float(rng.uniform(-0.3, 0.3)))
    return Play(person, contacts, hands, out)


@pytest.fixture(scope='module')
def plays(table) -> list[Play]:
    return [_play(table, seed) for seed in SEEDS]


def test_the_person_shoots_often_enough_for_150_shots_in_ten_minutes_mostly_banks(plays: list[Play]) -> None:
    kinds = Counter(shot.kind for play in plays for shot in play.person.shots)
    shots = kinds['straight_shot'] + kinds['bank_shot']
    assert shots * (600.0 / (PLAY_S * len(plays))) >= 150, kinds
    assert kinds['bank_shot'] > kinds['straight_shot'] > 0, kinds


def test_every_shot_is_struck_and_a_bank_shot_meets_the_rim_it_was_aimed_at(plays: list[Play]) -> None:
    struck = banked = banks = 0
    for game, shot in ((one, shot) for one in plays for shot in one.person.shots):
        after = [c for c in game.contacts if shot.time_s <= c.time_s <= shot.time_s + 1.5]
        hit = next((c for c in after if c.kind == 'person_paddle'), None)
        if hit is None:
            continue
        struck += 1
        if shot.kind == 'bank_shot':
            banks += 1
            nxt = next((c for c in after if c.time_s > hit.time_s + 0.02 and c.kind != 'person_paddle'), None)
            banked += nxt is not None and nxt.kind == 'rim' and nxt.y * shot.side > 0 and abs(nxt.x) < 0.9
    assert struck >= 0.8 * sum(len(play.person.shots) for play in plays)  # a person misses now and then
    assert banked >= 0.8 * banks
    assert sum(play.out['goal'] for play in plays) > 0


@pytest.mark.parametrize('game', range(len(SEEDS)))
def test_the_hand_keeps_a_persons_speed_and_acceleration(plays: list[Play], game: int) -> None:
    play = plays[game]
    limits = PersonParams()
    hands = np.array(play.hands)
    speed = np.hypot(hands[:, 3], hands[:, 4])
    assert speed.max() <= limits.max_speed + 1e-9
    dt = np.diff(hands[:, 0])
    acceleration = np.hypot(np.diff(hands[:, 3]), np.diff(hands[:, 4])) / dt
    moved_by_hand = np.diff(hands[:, 5]) == 0  # not where the puck knocked the mallet away
    assert moved_by_hand.mean() > 0.99
    assert acceleration[moved_by_hand].max() <= limits.max_acceleration * 1.001
    assert hands[:, 1].min() >= 0.0  # never past the centre line


def test_intent_labels_name_the_five_primitives_in_order_and_end_every_struck_shot_at_its_touch(plays: list[Play]) -> None:
    assert {'idle', 'bank_shot', 'straight_shot'} <= {label.kind for play in plays for label in play.person.intents}
    struck = 0
    for play in plays:
        intents = play.person.intents
        assert {label.kind for label in intents} <= set(KINDS)
        assert [label.step for label in intents] == list(range(len(intents)))
        assert all(a.stamp_ns < b.stamp_ns for a, b in itertools.pairwise(intents))
        for shot in play.person.shots:
            hit = next((c for c in play.contacts if c.kind == 'person_paddle' and shot.time_s <= c.time_s
                        <= shot.time_s + 0.6), None)
            if hit is None:
                continue  # a stroke that missed ended no instance
            struck += 1
            before = [i for i in intents if i.stamp_ns < round((hit.time_s - 0.005) * 1e9)]
            assert before[-1].kind == shot.kind  # the instance the touch ended is the stroke's kind
            after = intents[len(before)] if len(before) < len(intents) else None
            assert after is None or abs(after.stamp_ns / 1e9 - hit.time_s) < 0.005  # and the next one begins there
    assert struck >= 0.8 * sum(len(play.person.shots) for play in plays)


@dataclass(frozen=True)
class _Puck:
    x: float
    y: float
    vx: float
    vy: float


def test_the_person_reacts_to_what_they_saw_a_reaction_time_ago(table) -> None:
    """A puck that starts coming at 3 m/s (too fast to hit) is defended only after the delay; a fresh person idles till then."""
    for seed in range(5):
        person = ScriptedPerson(table, seed=seed)
        person.act(0.0, _Puck(-0.5, 0.0, 0.0, 0.0))
        t = 0.0
        while person.kind == 'idle':
            t += 0.001
            assert t < 0.5
            person.act(t, _Puck(-0.5 + 3.0 * (t - 0.01), 0.0, 3.0, 0.0) if t >= 0.01 else _Puck(-0.5, 0.0, 0.0, 0.0))
        assert person.kind == 'defend_goal'
        assert 0.15 <= t - 0.01 <= 0.25 + 1.0 / 60 + 0.002
