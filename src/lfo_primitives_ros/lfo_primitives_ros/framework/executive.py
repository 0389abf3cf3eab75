"""When the agent decides: the framework's primitive loop (paper, sections 2 and 5), task-generic.

At each observation: if no primitive is running, select one for the current state (kind by nearest
neighbour, sub-goal by LWL) and start it. A running primitive ends when its controller reports
(completion or failure), when it has run for its kind's time limit, or, with
``preempt_on_new_kind``, as soon as the state selects another kind. The paper allows all three;
preemption is off by default because with a few observed games the nearest neighbour flips
between kinds in the middle of a wall, and the agent then dithers between half-done primitives.

A primitive whose controller reports it over at once (within ``at_once_s`` of its decision: the maze's
roll to a corner the marble already sits in, a sub-goal the controller cannot begin) leaves the state as
it was, so the same decision would come again, and did, about 110 times in one practice game. The
decisions after it exclude the points it was made from, and those of any others that ended at once
since, until a primitive runs for longer or play stops.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

from lfo_msgs_py.values import ActivePrimitive, OutcomeResult, PrimitiveOutcome
from lfo_primitives_ros.framework.selection import Selector

__all__ = ['Executive', 'ExecutiveParams', 'executive_params']


@dataclass(frozen=True, kw_only=True)
class ExecutiveParams:
    time_limits_s: Mapping[str, float] = field(default_factory=dict)
    """Per kind; kinds not listed get ``default_time_limit_s``."""
    default_time_limit_s: float = 10.0
    preempt_on_new_kind: bool = False
    at_once_s: float = 0.25
    """A primitive reported over within this long of its decision ended at once. The maze's roll to the corner
    the marble sits in reports its capture after the 0.15 s capture dwell and a frame or two; the shortest
    primitive that did something, over six practice games, took 0.33 s (a leave_corner)."""


def executive_params(values: Mapping[str, Any], kinds: Sequence[str]) -> ExecutiveParams:
    """The selector's termination parameters (``time_limit_s.<kind>``, ``preempt_on_new_kind``) as ExecutiveParams."""
    return ExecutiveParams(
        time_limits_s={kind: values[f'time_limit_s.{kind}'] for kind in kinds if f'time_limit_s.{kind}' in values},
        preempt_on_new_kind=values.get('preempt_on_new_kind', ExecutiveParams.preempt_on_new_kind),
        at_once_s=values.get('at_once_s', ExecutiveParams.at_once_s))


class Executive:
    def __init__(self, selector: Selector | None, params: ExecutiveParams, *, first_sequence: int = 0) -> None:
        self.selector = selector
        """What decisions are made from; None until there is a database to select from."""
        self.params = params
        self.sequence = first_sequence
        """The last decision's number; a node starts it from the clock so a restart never reuses one."""
        self.active: ActivePrimitive | None = None
        self.ended: list[tuple[ActivePrimitive, OutcomeResult]] = []
        """Primitives this executive ended itself (time limit, preemption), for the caller to report."""
        self.spent: frozenset[int] = frozenset()
        """The points of the primitives that ended at once here: the next decisions do not use them."""
        self._points: frozenset[int] = frozenset()
        """The points the active decision was made from."""

    def update(self, now_ns: int, state: Sequence[float]) -> ActivePrimitive | None:
        """The new decision, if one is due at this state; None while the active primitive runs on."""
        if self.selector is None:
            return None
        active = self.active
        if active is not None:
            if (now_ns - active.stamp_ns) / 1e9 >= active.time_limit_s:
                self.ended.append((active, OutcomeResult.TIMED_OUT))
            elif self.params.preempt_on_new_kind and self.selector.decide(state, exclude=self.spent).kind != active.kind:
                self.ended.append((active, OutcomeResult.PREEMPTED))
            else:
                return None
            self.spent = frozenset()
        decision = self.selector.decide(state, exclude=self.spent)
        self._points = decision.points
        self.sequence += 1
        self.active = ActivePrimitive(
            stamp_ns=now_ns, sequence=self.sequence, kind=decision.kind, sub_goal=decision.sub_goal,
            time_limit_s=self.params.time_limits_s.get(decision.kind, self.params.default_time_limit_s),
            state=tuple(float(x) for x in state), basis=decision.neighbours, basis_weights=decision.weights,
            basis_distances=decision.distances, expected_cost_s=decision.expected_cost_s)
        return self.active

    def on_outcome(self, outcome: PrimitiveOutcome) -> bool:
        """A controller's report; True if it ended the active primitive (the next update decides anew)."""
        active = self.active
        if active is None or outcome.sequence != active.sequence or outcome.kind != active.kind:
            return False
        at_once = (outcome.stamp_ns - active.stamp_ns) / 1e9 <= self.params.at_once_s
        self.spent = self.spent | self._points if at_once else frozenset()
        self.active = None
        return True

    def stop(self) -> None:
        """Nothing runs (a game ended, the marble fell): a running primitive ends preempted, for the caller to report.

        What ended at once is forgotten: play goes on elsewhere (the marble put back past a failure).
        """
        if self.active is not None:
            self.ended.append((self.active, OutcomeResult.PREEMPTED))
        self.active = None
        self.spent = frozenset()

    def idle(self, now_ns: int) -> ActivePrimitive:
        """Stop, and the decision that says so: an empty kind, which every controller obeys by falling quiet."""
        self.stop()
        self.sequence += 1
        return ActivePrimitive(stamp_ns=now_ns, sequence=self.sequence, kind='')
