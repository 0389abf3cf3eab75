"""Whole games of the scripted person against the baseline through the real arm driver, in one process: enough shots."""

from __future__ import annotations

from collections import Counter

import pytest

from lfo_sim_bridge.hockey.play import GameResult, PlayParams, play_game

PLAY_S = 20.0
SEEDS = (0, 1, 2)
"""Three games: play is chaotic, one game's count says more about its seed than about the players."""


@pytest.fixture(scope='module')
def games() -> list[GameResult]:
    return [play_game(seed, PlayParams(duration_s=PLAY_S)) for seed in SEEDS]


def test_the_person_shoots_at_the_baseline_often_enough_for_150_shots_in_ten_minutes(games: list[GameResult]) -> None:
    kinds = sum((game.shots for game in games), Counter())
    minutes = sum(game.duration_s for game in games) / 60.0
    assert (kinds['straight_shot'] + kinds['bank_shot']) / minutes >= 15.0, kinds
    assert kinds['bank_shot'] > kinds['straight_shot'] > 0, kinds


def test_the_baseline_blocks_shots_and_the_game_goes_on(games: list[GameResult]) -> None:
    assert sum(game.robot_touches['block'] for game in games) > 0
    for game in games:
        assert game.events['served'] >= 1
        assert game.events['off_table'] == 0
