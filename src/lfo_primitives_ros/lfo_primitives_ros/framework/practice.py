"""Learning from practice: Q-learning combined with locally weighted learning over the primitive database.

Bentivegna & Atkeson (IROS 2003) give no formulas; this is the reading of ``system.md``. Every data
point ``i`` is an action, "do what was done at i" (its kind and sub-goal), and has a value ``Q_i``:
the expected cost-to-go (s, penalties included) after doing it near its start state. Observed
points start with the time their demonstration still took; practised points with what their own
execution measured.

- **Selection** (:class:`ValueSelector`): the ``candidates`` nearest points, and as many nearest
  observed ones, are the only actions considered (of those usable from the state: the maze's not
  across a wall, nor with a way over a hole, see :mod:`~lfo_primitives_ros.framework.selection`; a
  distance cost alone let a valuable point through a wall outweigh its distance), so the observed data bounds what is tried and
  practice points piling up at the states the agent visits never crowd the observed alternatives
  out of the choice (without that, a bad habit copied into practice points stayed). The one with the
  lowest ``Q_i + lambda d_i`` chooses the kind; ``lambda`` (``distance_cost_s``, seconds per unit
  of weighted distance) prices using an action far from where it was done. That minimum is also
  the state's value, ``V(s)``.
- **Sub-goal**: the LWL average over the ``n`` candidates of the chosen kind that count most,
  each weighted by its kernel ``K(d)`` and by ``exp(-(Q_i - Q_min) / tau)``, so better actions
  count for more. Exploration is only this choice among candidates: no noise is added (with
  noise on the sub-goals the agent fell and got stuck more often, in 40 games with a noisy board).
- **Update** (:func:`lesson`): a primitive runs from its decision to the next (or the goal); its
  cost ``c`` is the time it took (less any time a hand held the marble after a failure, as the
  task criterion counts it) plus 10 s per failure in it. The target is what the game then
  actually cost to its goal, ``c`` plus the costs of the primitives after it (learned when the
  game reaches the goal), or with ``one_step`` Q-learning's ``c + V(s')``, ``V`` the next
  decision's value (learned as each primitive ends). One-step targets lean on values that are
  themselves guesses: on 60 games with a noisy board they let optimistic values pull the agent
  into stuck loops (mean cost 29.7 s, against 28.1 s observation-only), where the game's own
  returns did not (26.8 s). Each point the sub-goal was made from moves
  ``Q_j += eta w_j (target - Q_j)`` (``w_j`` its share, the largest 1), and the execution itself
  becomes a new point, marked practice, with ``target`` as its value, unless one of those points
  lies within ``merge_distance`` of where it started: then that point's update is the lesson, and
  practice repeated at one state does not fill the database with copies that each need to be
  found out again.

Everything is computed from what the selector published with its decision
(:class:`~lfo_msgs_py.values.ActivePrimitive`) and the game events, so a learner needs no copy of
the selection parameters, and the in-process experiment and the ``practice_learner`` node learn
from the same stream by the same code (:class:`ExperienceTracker`).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Collection, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy.spatial import cKDTree

from lfo_msgs_py.values import ActivePrimitive, GameEvent, GameEventKind, PrimitiveInstance
from lfo_primitives_ros.framework.database import PointSet, PrimitiveDatabase
from lfo_primitives_ros.framework.games import PENALTY_S
from lfo_primitives_ros.framework.selection import Decision, Reachability, SelectionError, SelectionParams, Selector

__all__ = ['Experience', 'ExperienceTracker', 'Learner', 'LearningParams', 'PracticeParams', 'ValueSelector', 'learning_params',
           'lesson', 'practice_params']


@dataclass(frozen=True, kw_only=True)
class PracticeParams:
    candidates: int = 8
    """The k nearest points a decision chooses among."""
    distance_cost_s: float = 300.0
    """lambda: seconds of expected cost per unit of weighted distance from where an action was done."""
    value_temperature_s: float = 1.0
    """tau: a candidate this much costlier than the best of its kind counts e times less in the sub-goal."""

    def __post_init__(self) -> None:
        if self.candidates < 1:
            raise ValueError(f'candidates ({self.candidates}) must be at least 1')
        for name in ('distance_cost_s', 'value_temperature_s'):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0):
                raise ValueError(f'{name} ({value}) must be finite and non-negative')
        if self.value_temperature_s == 0:
            raise ValueError('value_temperature_s must be positive')


class ValueSelector(Selector):
    """Selection by value among the nearest points; the same queries as :class:`Selector`, the same usable points."""

    def __init__(self, points: PointSet, params: SelectionParams, practice: PracticeParams, *,
                 reachable: Reachability | None = None) -> None:
        super().__init__(points, params, reachable=reachable)
        if not np.all(np.isfinite(points.values)):
            raise SelectionError('some primitive values are unknown; every point needs a cost-to-go')
        self.practice = practice
        observed = np.flatnonzero(np.array(points.origins) == 'observed')
        self._observed = (observed, cKDTree(points.states[observed] * self._scale)) if 0 < len(observed) < len(points) \
            else None

    def with_points(self, points: PointSet) -> ValueSelector:
        """The same selection over a newer snapshot (after learning)."""
        return ValueSelector(points, self.params, self.practice, reachable=self.reachable)

    def _candidates(self, query: Sequence[float], exclude: Collection[int]) -> tuple[NDArray[np.intp], NDArray[np.float64],
                                                                                     NDArray[np.float64]]:
        state = self._state(query)
        index, distances = self._nearest(state, self.practice.candidates, exclude)
        if self._observed is not None:  # practice never crowds the observed actions out of the choice
            observed_i, observed_d = self._nearest(state, self.practice.candidates, exclude, self._observed)
            extra = ~np.isin(observed_i, index)
            index, distances = np.concatenate((index, observed_i[extra])), np.concatenate((distances, observed_d[extra]))
        return index, distances, self.points.values[index] + self.practice.distance_cost_s * distances

    def decide(self, query: Sequence[float], *, exclude: Collection[int] = ()) -> Decision:
        index, distances, scores = self._candidates(query, exclude)
        best = int(np.argmin(scores))
        code = int(self.points.kinds[index[best]])
        same = self.points.kinds[index] == code
        chosen, chosen_d = index[same], distances[same]
        values = self.points.values[chosen]
        weights = self.kernel_weights(chosen_d, -(values - values.min()) / self.practice.value_temperature_s)
        if len(chosen) > self.params.n:  # the n that count most, as the observation-only agent blends n
            top = np.argsort(-weights, kind='stable')[:self.params.n]
            chosen, chosen_d, weights = chosen[top], chosen_d[top], weights[top] / weights[top].max()
        sub_goal = self.blend(chosen, weights)
        order = np.argsort(chosen_d, kind='stable')
        return Decision(kind=self.points.kind_names[code], sub_goal=sub_goal,
                        neighbours=tuple(int(self.points.ids[i]) for i in chosen[order]),
                        distances=tuple(float(d) for d in chosen_d[order]),
                        weights=tuple(float(w) for w in weights[order]), expected_cost_s=float(scores[best]),
                        chooser=int(self.points.ids[index[best]]))


@dataclass(frozen=True, kw_only=True)
class Experience:
    """One executed primitive, from its decision to the next decision (or the goal)."""

    decision: ActivePrimitive
    game: int
    end_ns: int
    failures: int
    """Falls and stuck marbles while it ran (each costs 10 s)."""
    cost_to_go_s: float
    """The value of where it ended (the next decision's estimate; 0 at the goal)."""
    held_ns: int = 0
    """Time a hand held the marble after those failures (to RESUMED): not the primitive's."""

    @property
    def cost_s(self) -> float:
        return (self.end_ns - self.decision.stamp_ns - self.held_ns) / 1e9 + PENALTY_S * self.failures

    @property
    def target_s(self) -> float:
        return self.cost_s + self.cost_to_go_s


class ExperienceTracker:
    """Turns the selector's decisions and the game events into experiences, in stamp order.

    The two arrive on different topics, so in any order within a short while; items are held
    until ``settle_ns`` older than the caller's clock and then replayed by stamp (a game event
    before a decision of the same stamp). A primitive runs from its decision to the next decision
    of the same game, through idle spells (after a fall, play resumes and the selector decides
    again), and the last one to the goal. One decided by a selector that does not estimate values,
    or cut off by an aborted game or the start of another, teaches nothing. An item older than what
    was already replayed (a latched decision delivered late to a restarted learner) cannot be put
    in order any more and is dropped (counted in ``late``); stamps must not go back in time.
    """

    def __init__(self, *, settle_ns: int = 0) -> None:
        self.settle_ns = settle_ns
        self._held: list[tuple[int, bool, int, ActivePrimitive | GameEvent]] = []
        self._arrivals = 0
        self._game = 0
        self._pending: ActivePrimitive | None = None
        self._failures = 0
        self._failed_ns: int | None = None
        self._held_ns = 0
        self._replayed_ns = -(2**63)
        self.late = 0

    @property
    def game(self) -> int:
        """The game the items replayed so far are in."""
        return self._game

    def add(self, item: ActivePrimitive | GameEvent) -> None:
        if item.stamp_ns <= self._replayed_ns:
            self.late += 1
            return
        self._arrivals += 1
        self._held.append((item.stamp_ns, isinstance(item, ActivePrimitive), self._arrivals, item))

    def ready(self, now_ns: int) -> list[Experience]:
        """The experiences that the items held up to ``now_ns - settle_ns`` complete."""
        horizon = now_ns - self.settle_ns
        self._replayed_ns = max(self._replayed_ns, horizon)
        due = sorted((h for h in self._held if h[0] <= horizon), key=lambda h: h[:3])
        self._held = [h for h in self._held if h[0] > horizon]
        experiences = []
        for *_, item in due:
            experience = self._decision(item) if isinstance(item, ActivePrimitive) else self._event(item)
            if experience is not None:
                experiences.append(experience)
        return experiences

    def _close(self, end_ns: int, cost_to_go_s: float) -> Experience | None:
        pending, self._pending = self._pending, None
        if pending is None or pending.expected_cost_s < 0 or cost_to_go_s < 0:
            return None
        return Experience(decision=pending, game=self._game, end_ns=end_ns, failures=self._failures,
                          cost_to_go_s=cost_to_go_s, held_ns=self._held_ns)

    def _decision(self, decision: ActivePrimitive) -> Experience | None:
        if not decision.kind:  # idle: whatever ran stays open until play goes on or the game ends
            return None
        experience = self._close(decision.stamp_ns, decision.expected_cost_s) if self._pending else None
        self._pending, self._failures, self._held_ns = decision, 0, 0
        return experience

    def _event(self, event: GameEvent) -> Experience | None:
        if event.kind in (GameEventKind.FELL, GameEventKind.STUCK):
            self._failures += 1
            self._failed_ns = event.stamp_ns
        elif event.kind is GameEventKind.RESUMED and self._failed_ns is not None:
            self._held_ns += event.stamp_ns - self._failed_ns
            self._failed_ns = None
        elif event.kind is GameEventKind.GOAL:
            return self._close(event.stamp_ns, 0.0)
        elif event.kind in (GameEventKind.STARTED, GameEventKind.ABORTED):
            self._pending, self._game = None, event.game
        return None


@dataclass(frozen=True, kw_only=True)
class LearningParams:
    learning_rate: float = 0.5
    """eta: how far one experience moves a value towards its target."""
    merge_distance: float = 0.01
    """An execution this near (weighted distance) a point it was made from adds no new point."""
    one_step: bool = False
    """True: Q-learning's one-step target ``c + V(s')``, learned as each primitive ends. False:
    the game's own cost-to-go after the primitive, learned when the game reaches the goal."""
    source: str = 'practice'
    """The ``source`` of the practice points, so a run's own points can be told apart."""

    def __post_init__(self) -> None:
        if not 0 < self.learning_rate <= 1:
            raise ValueError(f'learning_rate ({self.learning_rate}) must be within (0, 1]')
        if not (math.isfinite(self.merge_distance) and self.merge_distance >= 0):
            raise ValueError(f'merge_distance ({self.merge_distance}) must be finite and non-negative')


def lesson(experience: Experience, params: LearningParams) -> tuple[dict[int, float], PrimitiveInstance | None]:
    """What one experience teaches: each basis point's learning rate, and the new practice point (if any)."""
    decision = experience.decision
    rates = {point: params.learning_rate * weight for point, weight in zip(decision.basis, decision.basis_weights,
                                                                             strict=True)}
    if any(d < params.merge_distance for d in decision.basis_distances):
        return rates, None
    instance = PrimitiveInstance(kind=decision.kind, start_state=decision.state, sub_goal=dict(decision.sub_goal),
                                 source=params.source, game=experience.game, start_ns=decision.stamp_ns,
                                 end_ns=experience.end_ns)
    return rates, instance


class Learner:
    """Learning from a cell's decisions and game events into a database: ``practice_learner``'s core.

    Each lesson is its own transaction (see :meth:`PrimitiveDatabase.learn`), so whatever kills
    the learner, every lesson committed before stays, and a restarted learner goes on with the
    next game (with game returns, the game it was killed in teaches nothing: its lessons needed
    its end).
    """

    def __init__(self, database: PrimitiveDatabase, params: LearningParams, *, settle_ns: int = 0) -> None:
        self.database = database
        self.params = params
        self.tracker = ExperienceTracker(settle_ns=settle_ns)
        self.lessons = 0
        self._game: list[Experience] = []
        """With game returns: this game's experiences, until it reaches the goal."""

    def add(self, item: ActivePrimitive | GameEvent) -> None:
        self.tracker.add(item)

    def commit(self, now_ns: int) -> list[int | None]:
        """Learn every experience complete by ``now_ns``; the ids of the practice points added (None: merged)."""
        added = []
        for experience in self._returns(self.tracker.ready(now_ns)):
            rates, instance = lesson(experience, self.params)
            added.append(self.database.learn(rates=rates, target=experience.target_s, instance=instance))
            self.lessons += 1
        return added

    def flush(self) -> list[int | None]:
        """Learn everything held, settled or not: the node is stopping (the last game's lessons are in)."""
        return self.commit(2**63 - 1)

    def _returns(self, experiences: list[Experience]) -> list[Experience]:
        """The experiences to learn from now: as they come (one step), or each game's once at its goal."""
        if self.params.one_step:
            return experiences
        due = []
        for experience in experiences:
            if self._game and self._game[-1].game != experience.game:
                self._game = []  # that game never reached its goal
            self._game.append(experience)
            if experience.cost_to_go_s == 0.0:  # the goal: now every cost-to-go is known
                to_go, returns = 0.0, []
                for earlier in reversed(self._game):
                    returns.append(dataclasses.replace(earlier, cost_to_go_s=to_go))
                    to_go += earlier.cost_s
                due += returns[::-1]
                self._game = []
        return due


def practice_params(values: Mapping[str, Any]) -> PracticeParams:
    """The selector's ``practice.*`` parameters (node or file values) as :class:`PracticeParams`."""
    defaults = PracticeParams()
    return PracticeParams(**{name: values.get(f'practice.{name}', getattr(defaults, name))
                             for name in ('candidates', 'distance_cost_s', 'value_temperature_s')})


def learning_params(values: Mapping[str, Any]) -> LearningParams:
    """The learner's parameters (node or file values) as :class:`LearningParams`."""
    defaults = LearningParams()
    return LearningParams(learning_rate=values.get('learning_rate', defaults.learning_rate),
                          merge_distance=values.get('merge_distance', defaults.merge_distance),
                          source=values.get('source', defaults.source))
