"""How a chosen primitive runs: only its kind commands, one report per decision, limits end it, one loop for all."""

from __future__ import annotations

from dataclasses import dataclass, field

from lfo_msgs_py.values import ActivePrimitive, OutcomeResult
from lfo_primitives_ros.framework.executive import Executive, ExecutiveParams
from lfo_primitives_ros.framework.selection import SelectionParams, Selector
from lfo_primitives_ros.framework.stepping import CANNOT_BEGIN, LIMIT_MARGIN_S, AgentLoop, ControllerGate
from support.primitives import points

S = 1_000_000_000


@dataclass(frozen=True)
class Obs:
    stamp_ns: int
    x: float

    @property
    def state(self) -> tuple[float]:
        return (self.x,)


@dataclass
class Scripted:
    """A controller that commands its kind's name and completes once the state passes ``done_at``."""

    kind: str
    done_at: float = 1e9
    begun: list[dict[str, float]] = field(default_factory=list)

    def begin(self, obs: Obs, sub_goal: dict[str, float]) -> None:
        if 'x' not in sub_goal:
            raise ValueError(f'a {self.kind} sub-goal needs x')
        self.begun.append(sub_goal)

    def step(self, obs: Obs) -> tuple[object, OutcomeResult | None, str]:
        if obs.x >= self.done_at:
            return self.kind, OutcomeResult.COMPLETED, 'arrived'
        return self.kind, None, ''


def _decision(sequence: int, kind: str, *, limit_s: float = 2.0, sub_goal: dict[str, float] | None = None) -> ActivePrimitive:
    return ActivePrimitive(stamp_ns=0, sequence=sequence, kind=kind, sub_goal={'x': 1.0} if sub_goal is None else sub_goal,
                           time_limit_s=limit_s)


def test_a_gate_commands_only_while_the_decision_names_its_kind_and_reports_once() -> None:
    gate = ControllerGate(Scripted('guide', done_at=0.5))
    assert gate.on_observation(Obs(0, 0.0)) == (None, None)  # no decision yet
    assert gate.on_decision(_decision(1, 'roll_off_wall'), Obs(0, 0.0)) is None
    assert gate.on_observation(Obs(1, 0.1)) == (None, None)  # another kind runs
    assert gate.on_decision(_decision(2, 'guide'), None) is None  # begins at the next observation
    assert gate.on_observation(Obs(2, 0.2)) == ('guide', None)
    command, outcome = gate.on_observation(Obs(3, 0.6))
    assert command == 'guide' and outcome is not None
    assert (outcome.sequence, outcome.kind, outcome.result, outcome.detail) == (2, 'guide', OutcomeResult.COMPLETED, 'arrived')
    assert gate.on_observation(Obs(4, 0.7)) == (None, None)  # reported: quiet until the next decision
    assert gate.on_decision(_decision(2, 'guide'), Obs(5, 0.7)) is None  # the same decision again changes nothing
    assert gate.on_observation(Obs(6, 0.8)) == (None, None)
    gate.on_decision(_decision(3, ''), Obs(7, 0.8))  # idle
    assert gate.on_observation(Obs(8, 0.9)) == (None, None)


def test_a_gate_ends_a_primitive_the_selector_left_running_past_its_limit() -> None:
    gate = ControllerGate(Scripted('guide'))
    gate.on_decision(_decision(1, 'guide', limit_s=1.0), Obs(0, 0.0))
    assert gate.on_observation(Obs(round((1.0 + LIMIT_MARGIN_S) * S), 0.1))[0] == 'guide'
    command, outcome = gate.on_observation(Obs(round((1.0 + LIMIT_MARGIN_S) * S) + 1, 0.1))
    assert command is None and outcome is not None and outcome.result is OutcomeResult.TIMED_OUT


def test_a_sub_goal_the_controller_cannot_use_is_reported_failed_and_never_commanded() -> None:
    gate = ControllerGate(Scripted('guide'))
    failed = gate.on_decision(_decision(1, 'guide', sub_goal={'y': 1.0}), Obs(0, 0.0))
    assert failed is not None and failed.result is OutcomeResult.FAILED and failed.detail.startswith(CANNOT_BEGIN)
    assert gate.on_observation(Obs(1, 0.0)) == (None, None)


DATA = points([(0.0,), (1.0,)], ['guide', 'roll_off_wall'], [{'x': 1.0}, {'x': 2.0}])


def _loop() -> AgentLoop:
    executive = Executive(Selector(DATA, SelectionParams(weights=(1.0,), alpha=0.0, n=1)),
                          ExecutiveParams(time_limits_s={'guide': 2.0}))
    return AgentLoop(executive, {'guide': Scripted('guide', done_at=0.4), 'roll_off_wall': Scripted('roll_off_wall')})


def test_the_loop_decides_steps_the_chosen_controller_and_decides_again_when_it_reports() -> None:
    loop = _loop()
    first = loop.step(Obs(0, 0.1))
    assert first.decision is not None and first.decision.kind == 'guide' and first.command == 'guide'
    assert loop.step(Obs(S // 60, 0.2)).decision is None
    done = loop.step(Obs(2 * S // 60, 0.45))
    assert [o.result for o in done.outcomes] == [OutcomeResult.COMPLETED]
    nxt = loop.step(Obs(3 * S // 60, 0.9))
    assert nxt.decision is not None and nxt.decision.kind == 'roll_off_wall' and nxt.command == 'roll_off_wall'
    assert [(p.decision.kind, p.result) for p in loop.primitives] == [('guide', OutcomeResult.COMPLETED),
                                                                       ('roll_off_wall', None)]


def test_the_loop_ends_a_primitive_at_its_kinds_time_limit_and_stops_every_controller_when_told() -> None:
    loop = _loop()
    loop.step(Obs(0, 0.0))
    again = loop.step(Obs(2 * S, 0.0))  # guide's limit is 2 s: ended by the selector, decided anew
    assert [o.result for o in again.outcomes] == [OutcomeResult.TIMED_OUT] and again.decision is not None
    loop.stop(3 * S)
    assert loop.primitives[-1].result is OutcomeResult.PREEMPTED
    assert all(not gate.running for gate in loop.gates.values())
    loop.reset(4 * S)
    assert loop.primitives == []
