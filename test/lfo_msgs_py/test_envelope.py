"""The versioned JSON envelope: every value survives the trip, every malformed text is refused clearly."""

from __future__ import annotations

import json
import re

import pytest
from hypothesis import given
from hypothesis import strategies as st

from lfo_msgs_py import envelope
from lfo_msgs_py.envelope import EncodingError
from lfo_msgs_py.values import (
    ActivePrimitive,
    GameEvent,
    GameEventKind,
    IntentLabel,
    OutcomeResult,
    PrimitiveInstance,
    PrimitiveOutcome,
)

finite = st.floats(allow_nan=False, allow_infinity=False)
stamps = st.integers(min_value=0, max_value=2**62)
kinds = st.sampled_from(['roll_to_corner', 'roll_off_wall', 'guide', 'roll_from_wall', 'leave_corner', 'bank_shot'])
sub_goals = st.dictionaries(st.from_regex(r'[a-z][a-z0-9_]{0,15}', fullmatch=True), finite, max_size=6)

active_primitives = st.builds(
    ActivePrimitive, stamp_ns=stamps, sequence=st.integers(0, 2**40), kind=kinds, sub_goal=sub_goals,
    time_limit_s=st.floats(0, 60),
)
outcomes = st.builds(
    PrimitiveOutcome, stamp_ns=stamps, sequence=st.integers(0, 2**40), kind=kinds,
    result=st.sampled_from(OutcomeResult), detail=st.text(max_size=40),
)
instances = st.builds(
    PrimitiveInstance, kind=kinds, start_state=st.tuples(*[finite] * 6), sub_goal=sub_goals,
    source=st.text(min_size=1, max_size=60), game=st.integers(0, 10_000), start_ns=stamps, end_ns=stamps,
)
events = st.builds(
    GameEvent, stamp_ns=stamps, game=st.integers(0, 10_000), kind=st.sampled_from(GameEventKind),
    x=finite, y=finite, detail=st.text(max_size=40),
)

intents = st.builds(IntentLabel, stamp_ns=stamps, game=st.integers(0, 10_000), step=st.integers(0, 100), kind=kinds)


@given(st.one_of(active_primitives, outcomes, instances, events, intents))
def test_every_envelope_value_round_trips(value: object) -> None:
    assert envelope.decode(envelope.encode(value), type(value)) == value


def test_the_documented_example_decodes() -> None:
    docstring = envelope.__doc__ or ''
    text = docstring[docstring.index('{"schema"'):docstring.index('}}') + 2]
    value = envelope.decode(text, ActivePrimitive)
    assert value.sub_goal == {'vx': 0.05, 'bx': 0.01}
    assert value.sequence == 7 and value.basis == (12, 40)


def _active(**data_changes: object) -> str:
    data = {'stamp_ns': 1, 'sequence': 2, 'kind': 'guide', 'sub_goal': {'vx': 0.1}, 'time_limit_s': 1.0, 'state': [],
            'basis': [], 'basis_weights': [], 'basis_distances': [], 'expected_cost_s': -1.0}
    data.update(data_changes)
    return json.dumps({'schema': ActivePrimitive.SCHEMA, 'version': 2, 'data': data})


@pytest.mark.parametrize(
    ('text', 'reason'),
    [
        ('not json', 'not valid JSON'),
        ('[1, 2]', 'expected a JSON object'),
        ('{"schema": "lfo/GameEvent", "version": 1, "data": {}}', "expected schema 'lfo/ActivePrimitive'"),
        ('{"schema": "lfo/ActivePrimitive", "version": 1, "data": {}}', 'version 1 is not supported'),
        ('{"schema": "lfo/ActivePrimitive", "version": 2}', '"data" must be a JSON object'),
        (_active(extra=1), 'unknown field(s) extra'),
        (_active().replace('"kind": "guide", ', ''), 'missing field(s) kind'),
        (_active(sequence=2.5), 'ActivePrimitive.sequence: expected an integer'),
        (_active(sequence=True), 'ActivePrimitive.sequence: expected an integer'),
        (_active(time_limit_s='1'), 'ActivePrimitive.time_limit_s: expected a number'),
        (_active(sub_goal=[1.0]), 'ActivePrimitive.sub_goal: expected an object'),
        (_active().replace('"vx": 0.1', '"vx": NaN'), 'NaN is not a finite number'),
        (_active().replace('"vx": 0.1', '"vx": Infinity'), 'Infinity is not a finite number'),
        (_active().replace('"vx": 0.1', '"vx": 1e999'), 'ActivePrimitive.sub_goal.vx: inf is not finite'),
    ],
)
def test_malformed_envelopes_are_refused_with_the_reason(text: str, reason: str) -> None:
    with pytest.raises(EncodingError) as error:
        envelope.decode(text, ActivePrimitive)
    assert reason in str(error.value)


def test_an_unknown_enum_value_names_the_allowed_ones() -> None:
    text = envelope.encode(GameEvent(stamp_ns=0, game=1, kind=GameEventKind.GOAL)).replace('"goal"', '"won"')
    with pytest.raises(EncodingError, match=re.escape("lfo/GameEvent.kind: 'won' is not one of 'started'")):
        envelope.decode(text, GameEvent)


def test_a_non_finite_value_is_not_encoded() -> None:
    with pytest.raises(EncodingError, match='not finite'):
        envelope.encode(ActivePrimitive(stamp_ns=0, sequence=0, kind='guide', sub_goal={'vx': float('nan')}))
