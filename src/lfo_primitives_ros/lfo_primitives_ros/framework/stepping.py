"""How a primitive runs once it is chosen (paper, sections 2 and 3.2), task-generic and written once.

The graph splits the agent over processes: ``primitive_selector`` runs the
:class:`~lfo_primitives_ros.framework.executive.Executive` (decisions, time limits, preemption),
and every controller process runs a :class:`ControllerGate` (only the chosen kind commands; it
reports how its primitive ended). In-process games (the experiment harnesses, tests) compose the
very same two pieces in :class:`AgentLoop`, so the rules a game is played by cannot drift between
the robot's graph and the harness.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Protocol

from lfo_msgs_py.values import ActivePrimitive, OutcomeResult, PrimitiveOutcome
from lfo_primitives_ros.framework.executive import Executive

__all__ = ['CANNOT_BEGIN', 'LIMIT_MARGIN_S', 'AgentLoop', 'Controller', 'ControllerGate', 'Observation', 'RunningPrimitive',
           'Step']

LIMIT_MARGIN_S = 0.5
"""How far past its time limit a controller drives on before ending its primitive itself.

The selector normally ends a primitive at its limit; the margin only matters when the selector is
gone or late, and then a controller must not drive on alone."""

CANNOT_BEGIN = 'cannot begin'
"""How the detail of a primitive its controller could not begin (a sub-goal it cannot use) starts."""


class Observation(Protocol):
    """What a task observes once per camera frame: when, and the state decisions are made in."""

    @property
    def stamp_ns(self) -> int: ...

    @property
    def state(self) -> Sequence[float]: ...


class Controller(Protocol):
    """A primitive's action controller: begun with a sub-goal, then stepped at every observation."""

    kind: str

    def begin(self, obs: Observation, sub_goal: dict[str, float]) -> None:
        """Raises ValueError for a sub-goal this controller cannot use."""
        ...

    def step(self, obs: Observation) -> tuple[object, OutcomeResult | None, str]:
        """The command to send now, and the primitive's result once it has ended (with why)."""
        ...

    def describe(self) -> Mapping[str, str]:
        """What it acts on besides the observation (a layout, environment models and what they know), for
        ``/diagnostics`` and the log: a controller whose models learn says here what they have learned."""
        ...


@dataclass(slots=True)
class RunningPrimitive:
    """One primitive the agent ran: the decision, where it began and how it ended."""

    decision: ActivePrimitive
    began_state: tuple[float, ...]
    result: OutcomeResult | None = None
    """None while it runs."""
    detail: str = 'running'


class ControllerGate:
    """One controller, commanding only while the current decision names its kind.

    A decision of its kind begins it with the newest observation (or the next one, if there is
    none yet); any other decision, the idle one included, takes it away silently (whoever decided
    reports that). It reports once per decision: a primitive that ended, or could not begin, is not
    begun again until the next decision.
    """

    def __init__(self, controller: Controller, *, limit_margin_s: float = LIMIT_MARGIN_S) -> None:
        self.controller = controller
        self.kind = controller.kind
        self.limit_margin_s = limit_margin_s
        self.active: ActivePrimitive | None = None
        self.running = False
        self._began_ns = 0
        self._reported: int | None = None

    def on_decision(self, decision: ActivePrimitive, latest: Observation | None) -> PrimitiveOutcome | None:
        """Follow a new decision; the outcome to report if this controller could not begin it."""
        if self.active is not None and decision.sequence == self.active.sequence:
            return None
        self.active = decision
        self.running = False
        if decision.kind == self.kind and latest is not None:
            return self._begin(latest)
        return None

    def on_observation(self, obs: Observation) -> tuple[object | None, PrimitiveOutcome | None]:
        """The command to send for this observation (None: stay quiet), and an outcome to report."""
        active = self.active
        if active is None or active.kind != self.kind:
            return None, None
        if not self.running:
            if self._reported == active.sequence:
                return None, None
            failed = self._begin(obs)
            if failed is not None or not self.running:
                return None, failed
        limit_s = active.time_limit_s
        if limit_s > 0 and (obs.stamp_ns - self._began_ns) / 1e9 > limit_s + self.limit_margin_s:
            self.running = False
            return None, self._outcome(obs.stamp_ns, OutcomeResult.TIMED_OUT, 'time limit passed with no new decision')
        command, result, detail = self.controller.step(obs)
        if result is None:
            return command, None
        self.running = False
        return command, self._outcome(obs.stamp_ns, result, detail)

    def _begin(self, obs: Observation) -> PrimitiveOutcome | None:
        assert self.active is not None
        try:
            self.controller.begin(obs, self.active.sub_goal)
        except ValueError as error:
            return self._outcome(obs.stamp_ns, OutcomeResult.FAILED, f'{CANNOT_BEGIN}: {error}')
        self._began_ns = obs.stamp_ns
        self.running = True
        return None

    def _outcome(self, stamp_ns: int, result: OutcomeResult, detail: str) -> PrimitiveOutcome:
        assert self.active is not None
        self._reported = self.active.sequence
        return PrimitiveOutcome(stamp_ns=stamp_ns, sequence=self.active.sequence, kind=self.active.kind,
                                result=result, detail=detail)


@dataclass(frozen=True, slots=True)
class Step:
    """What one observation did: the new decision (if any), the command sent, the outcomes reported."""

    decision: ActivePrimitive | None
    command: object | None
    outcomes: tuple[PrimitiveOutcome, ...]


@dataclass(slots=True)
class AgentLoop:
    """The selector's executive and every kind's controller gate in one process, stepped per observation.

    Exactly what the graph does with one message hop less: decide (the executive, with its time
    limits), hand the decision to every gate, step the one that runs, and give its outcome back to
    the executive.
    """

    executive: Executive
    controllers: Mapping[str, Controller]
    gates: dict[str, ControllerGate] = field(init=False)
    primitives: list[RunningPrimitive] = field(default_factory=list)
    """Every primitive run since the last :meth:`reset`, in order."""

    def __post_init__(self) -> None:
        self.gates = {kind: ControllerGate(controller) for kind, controller in self.controllers.items()}

    def reset(self, now_ns: int) -> None:
        """A new game: nothing runs, and nothing is remembered of the last one."""
        self.stop(now_ns)
        self.primitives = []

    def stop(self, now_ns: int) -> None:
        """Nothing runs (a game ended, the marble fell): every controller falls quiet."""
        self.executive.stop()
        self._settle(self.executive.ended, now_ns)
        for gate in self.gates.values():
            gate.active, gate.running = None, False

    def step(self, obs: Observation) -> Step:
        decision = self.executive.update(obs.stamp_ns, obs.state)
        outcomes = self._settle(self.executive.ended, obs.stamp_ns)
        command = None
        if decision is not None:
            self.primitives.append(RunningPrimitive(decision=decision, began_state=tuple(obs.state)))
            for gate in self.gates.values():
                failed = gate.on_decision(decision, obs)
                if failed is not None:
                    outcomes.append(self._report(failed))
        active = self.executive.active
        running = self.gates.get(active.kind) if active is not None else None
        if running is not None:
            command, outcome = running.on_observation(obs)
            if outcome is not None:
                outcomes.append(self._report(outcome))
        return Step(decision=decision, command=command, outcomes=tuple(outcomes))

    def _settle(self, ended: list[tuple[ActivePrimitive, OutcomeResult]], now_ns: int) -> list[PrimitiveOutcome]:
        """The primitives the executive ended itself, as the outcomes the selector would report."""
        outcomes = []
        for primitive, result in ended:
            self._record(primitive.sequence, result, 'ended by the selector')
            outcomes.append(PrimitiveOutcome(stamp_ns=now_ns, sequence=primitive.sequence,
                                             kind=primitive.kind, result=result, detail='ended by the selector'))
        ended.clear()
        return outcomes

    def _report(self, outcome: PrimitiveOutcome) -> PrimitiveOutcome:
        self.executive.on_outcome(outcome)
        self._record(outcome.sequence, outcome.result, outcome.detail)
        return outcome

    def _record(self, sequence: int, result: OutcomeResult, detail: str) -> None:
        for primitive in reversed(self.primitives):
            if primitive.decision.sequence == sequence:
                if primitive.result is None:
                    primitive.result, primitive.detail = result, detail
                return
