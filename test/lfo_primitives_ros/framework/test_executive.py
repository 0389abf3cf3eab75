"""When the agent decides: at the start, when a controller reports, at the time limit, on a new kind."""

from __future__ import annotations

from lfo_msgs_py.values import OutcomeResult, PrimitiveOutcome
from lfo_primitives_ros.framework.executive import Executive, ExecutiveParams
from lfo_primitives_ros.framework.selection import SelectionParams, Selector
from support.primitives import points

S = 1_000_000_000
DATA = points([(0.0,), (1.0,)], ['guide', 'roll_off_wall'], [{'x': 1.0}, {'x': 2.0}])


def _executive(**params) -> Executive:
    return Executive(Selector(DATA, SelectionParams(weights=(1.0,), alpha=0.0, n=1)),
                     ExecutiveParams(time_limits_s={'guide': 2.0}, **params))


def _outcome(sequence: int, *, stamp_ns: int = 0, kind: str = 'guide') -> PrimitiveOutcome:
    return PrimitiveOutcome(stamp_ns=stamp_ns, sequence=sequence, kind=kind, result=OutcomeResult.COMPLETED)


def test_a_primitive_runs_until_its_controller_reports_then_a_new_decision_is_made() -> None:
    executive = _executive()
    first = executive.update(0, (0.1,))
    assert first is not None and first.kind == 'guide' and first.sub_goal == {'x': 1.0} and first.time_limit_s == 2.0
    assert executive.update(S // 2, (0.9,)) is None  # still running, though the state now selects another kind
    assert not executive.on_outcome(_outcome(first.sequence + 7))  # a stale report changes nothing
    assert executive.on_outcome(_outcome(first.sequence))
    second = executive.update(S, (0.9,))
    assert second is not None and second.kind == 'roll_off_wall' and second.sequence > first.sequence
    assert second.time_limit_s == ExecutiveParams().default_time_limit_s


def test_the_time_limit_ends_a_primitive_and_says_so() -> None:
    executive = _executive()
    first = executive.update(0, (0.1,))
    assert executive.update(2 * S - 1, (0.1,)) is None
    again = executive.update(2 * S, (0.1,))
    assert again is not None and again.sequence == first.sequence + 1
    assert executive.ended == [(first, OutcomeResult.TIMED_OUT)]


def test_preemption_on_a_new_kind_is_an_option() -> None:
    executive = _executive(preempt_on_new_kind=True)
    first = executive.update(0, (0.1,))
    assert executive.update(S // 10, (0.2,)) is None  # same kind: runs on
    second = executive.update(S // 5, (0.9,))
    assert second is not None and second.kind == 'roll_off_wall'
    assert executive.ended == [(first, OutcomeResult.PREEMPTED)]


def test_a_report_of_another_kind_under_the_same_number_is_not_taken() -> None:
    executive = _executive()
    first = executive.update(0, (0.1,))
    stale = PrimitiveOutcome(stamp_ns=0, sequence=first.sequence, kind='roll_off_wall', result=OutcomeResult.COMPLETED)
    assert not executive.on_outcome(stale) and executive.active == first


def test_stopping_ends_the_running_primitive_preempted() -> None:
    executive = _executive()
    first = executive.update(0, (0.1,))
    executive.stop()
    assert executive.ended == [(first, OutcomeResult.PREEMPTED)] and executive.active is None


def test_without_a_selector_nothing_is_decided_and_idle_silences_with_a_new_sequence() -> None:
    executive = Executive(None, ExecutiveParams())
    assert executive.update(0, (0.1,)) is None
    executive.selector = _executive().selector
    first = executive.update(S, (0.1,))
    idle = executive.idle(2 * S)
    assert idle.kind == '' and idle.sequence > first.sequence and executive.active is None
    assert executive.update(3 * S, (0.1,)).sequence > idle.sequence


def test_a_primitive_that_ends_at_once_is_not_chosen_again_until_one_runs_or_play_stops() -> None:
    executive = _executive()
    first = executive.update(0, (0.1,))
    assert first is not None and first.kind == 'guide'
    assert executive.on_outcome(_outcome(first.sequence, stamp_ns=S // 10))  # over at once: nothing changed
    second = executive.update(S // 10, (0.1,))
    assert second is not None and second.kind == 'roll_off_wall' and executive.spent == {100}
    assert executive.on_outcome(_outcome(second.sequence, stamp_ns=2 * S, kind='roll_off_wall'))  # it ran: forgotten
    third = executive.update(2 * S, (0.1,))
    assert third is not None and third.kind == 'guide' and executive.spent == frozenset()
    executive.on_outcome(_outcome(third.sequence, stamp_ns=2 * S))
    assert executive.spent == {100}
    executive.stop()  # a fall, a game's end: the marble is elsewhere when play goes on
    assert executive.spent == frozenset() and executive.update(3 * S, (0.1,)).kind == 'guide'
