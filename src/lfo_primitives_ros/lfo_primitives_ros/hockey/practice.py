"""Learning from the robot's own shots: each of its paddle's impacts, and the puck's flight after it, as model samples.

The paper's hockey agent "whenever it observes its own shot calculates the parameters in the same way as
if it were observing a human": the same recogniser (:class:`~lfo_primitives_ros.hockey.recognition.HockeyRecognizer`)
that reads the person's impacts reads the robot's, from what the cell sees. The robot's arm does not hit
like the person's hand, so what its own impacts teach is what its models lack; the person's impacts are
already in the observed data and give nothing here.

A shot (:class:`ShotSamples`) is one impact of the robot's paddle: its ``paddle_impact`` sample, and the
``rim_impact`` and ``free_motion`` samples of the puck's flight after it, until the next paddle's impact
(either player's), the puck reaching the person's end, the puck out of play (a goal, off the table, a
serve, the game's end) or the end of the stream. It is returned once every sample of that flight is in
(the recogniser's runs through it have ended), so a learner can store it as one transaction and the
models learn from the whole shot or none of it. Every sample is marked ``origin='practice'`` and carries
the game of the impact.

What is learned reaches the controllers through the database: :class:`FollowedModels` relearns the
environment models whenever its revision changes, in a thread of its own (learning takes a few tenths of a
second, and the controllers plan at camera rate), and a controller takes the newest when a primitive begins.
"""

from __future__ import annotations

import bisect
import dataclasses
import math
import threading
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path

from lfo_msgs_py.values import GameEvent, GameEventKind, ObjectState
from lfo_primitives_ros.framework.database import DatabaseError, ModelSample, PrimitiveDatabase
from lfo_primitives_ros.hockey.models import LEARNING, LearnedModels, Learning
from lfo_primitives_ros.hockey.recognition import ROBOT_PADDLE, HockeyRecognizer, RecognitionParams
from lfo_primitives_ros.hockey.table import Table

__all__ = ['FollowedModels', 'ShotLearning', 'ShotSamples']

_OUT_OF_PLAY = frozenset({GameEventKind.STARTED, GameEventKind.GOAL, GameEventKind.STUCK, GameEventKind.SERVED,
                          GameEventKind.OFF_TABLE, GameEventKind.ENDED, GameEventKind.ABORTED})
"""Events after which the puck's path is no longer the flight of a shot."""
_CLOCK_RESTARTED_S = 5.0
"""A sighting this far behind the last is on a clock that started again (the recogniser's rule too)."""


@dataclass(frozen=True, slots=True)
class ShotSamples:
    """One impact of the robot's paddle and what the puck's flight after it showed, all ``origin='practice'``."""

    time_s: float
    """When the paddle met the puck (s, the inputs' clock)."""
    samples: tuple[ModelSample, ...]
    """The impact's ``paddle_impact`` sample first, then the flight's, in the order they were found."""


@dataclass(slots=True)
class _Shot:
    start_s: float
    samples: list[ModelSample] = field(default_factory=list)
    end_s: float = math.inf
    """When the next paddle met the puck (inf until one did)."""


class ShotLearning:
    """The robot's shots from observed play, as the recogniser is fed; each input returns the shots it completed.

    ``follow_games=False`` takes all play as one game from the first sighting (a drill, no referee).
    """

    def __init__(self, table: Table, *, source: str = 'practice', params: RecognitionParams | None = None,
                 follow_games: bool = True) -> None:
        self.recognizer = HockeyRecognizer(table, params, source=source, follow_games=follow_games)
        self._end_x = table.length / 2 - table.puck_radius - self.recognizer.params.rim_margin_m
        """A puck centre this far towards the person (m) is at their end rim or in their goal: the flight is over."""
        self._at_end = False
        self._last_puck_s = -math.inf
        self._boundaries: list[float] = []
        """Sorted moments (s) a flight ends without a paddle: the puck at the person's end, out of play."""
        self._shots: list[_Shot] = []

    def on_puck(self, state: ObjectState) -> list[ShotSamples]:
        t = state.stamp_ns / 1e9
        if t < self._last_puck_s - _CLOCK_RESTARTED_S:  # a restarted clock: nothing before it ends a shot after
            self._boundaries.clear()
            self._shots.clear()
        self._last_puck_s = t
        at_end = state.x >= self._end_x
        if at_end and not self._at_end:
            bisect.insort(self._boundaries, t)
        self._at_end = at_end
        self.recognizer.on_puck(state)
        return self._collect(final=False)

    def on_robot_paddle(self, stamp_ns: int, x: float, y: float, vx: float, vy: float) -> list[ShotSamples]:
        """The robot's paddle (m, m/s, table frame), e.g. from the arm's forward kinematics."""
        self.recognizer.on_robot_paddle(stamp_ns, x, y, vx, vy)
        return self._collect(final=False)

    def on_person_paddle(self, state: ObjectState) -> list[ShotSamples]:
        self.recognizer.on_person_paddle(state)
        return self._collect(final=False)

    def on_game_event(self, event: GameEvent) -> list[ShotSamples]:
        if event.kind in _OUT_OF_PLAY:
            bisect.insort(self._boundaries, event.stamp_ns / 1e9)
        self.recognizer.on_game_event(event)
        return self._collect(final=False)

    def finish(self) -> list[ShotSamples]:
        """The end of the stream: the shots whose flights were seen, as far as they were seen."""
        self.recognizer.finish()
        return self._collect(final=True)

    def _flight_end(self, shot: _Shot) -> float:
        i = bisect.bisect_right(self._boundaries, shot.start_s)
        return min(shot.end_s, self._boundaries[i] if i < len(self._boundaries) else math.inf)

    def _collect(self, *, final: bool) -> list[ShotSamples]:
        for obstacle, sample in self.recognizer.take_attributed_samples():
            t = sample.stamp_ns / 1e9
            if sample.model == 'paddle_impact':  # any paddle ends the flights before it; the robot's starts one
                for shot in self._shots:
                    if shot.start_s < t < shot.end_s:
                        shot.end_s = t
                if obstacle == ROBOT_PADDLE:
                    self._shots.append(_Shot(start_s=t, samples=[sample]))
                continue
            for shot in self._shots:
                if shot.start_s < t < self._flight_end(shot):
                    shot.samples.append(sample)
        settled = math.inf if final else self.recognizer.settled_s
        done, waiting = [], []
        for shot in self._shots:
            (done if final or self._flight_end(shot) <= settled else waiting).append(shot)
        self._shots = waiting
        # No impact found from now on is before what has settled: older boundaries end no shot to come.
        oldest = min([settled, *(s.start_s for s in waiting)])
        del self._boundaries[:bisect.bisect_left(self._boundaries, oldest)]
        return [self._practice(shot) for shot in done]

    @staticmethod
    def _practice(shot: _Shot) -> ShotSamples:
        game = shot.samples[0].game
        return ShotSamples(time_s=shot.start_s, samples=tuple(dataclasses.replace(s, origin='practice', game=game)
                                                              for s in shot.samples))


class FollowedModels:
    """The environment models learned from a database's samples, learnt again whenever its revision changes.

    :attr:`current` is always a complete set of models: a relearning replaces it in one assignment once it
    is done, so a reader in another thread sees the old models or the new, never a mix. With ``period_s``
    a daemon thread polls the database (its own connection: one per thread, as sqlite3 wants); without,
    the caller relearns when it wants with :meth:`refresh` (an in-process harness, between shots).
    Raises DatabaseError or ValueError if the models cannot be learned at first (no such database, a
    model without samples); a later failure keeps the models learned before and is kept in :attr:`problem`.
    """

    def __init__(self, path: str | Path, *, period_s: float | None = 1.0,
                 learning: Mapping[str, Learning] = LEARNING) -> None:
        self.path = Path(path)
        self._learning = learning
        self.problem = ''
        self.relearnt = 0
        """How many times the models were learnt again since the first."""
        with PrimitiveDatabase(self.path, task='hockey') as database:
            self.current = LearnedModels.from_database(database, learning)
        self._stop = threading.Event()
        if period_s is not None:
            threading.Thread(target=self._follow, args=(period_s,), name='models-relearn', daemon=True).start()

    def refresh(self, database: PrimitiveDatabase) -> bool:
        """Learn the models again if ``database`` has changed since they were learnt; whether it had."""
        if database.revision == self.current.revision:
            return False
        self.current = LearnedModels.from_database(database, self._learning)
        self.relearnt += 1
        return True

    def close(self) -> None:
        """Stop following the database (the thread ends at its next poll)."""
        self._stop.set()

    def _follow(self, period_s: float) -> None:
        while not self._stop.wait(period_s):
            try:
                with PrimitiveDatabase(self.path, task='hockey') as database:
                    self.refresh(database)
            except (DatabaseError, ValueError) as error:
                self.problem = f'keeping the models of revision {self.current.revision}: {error}'
            else:
                self.problem = ''
