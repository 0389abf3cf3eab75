"""``maze_referee_agreement``: the referee that judges from the camera, measured against the simulator's ground truth.

    ros2-run lfo_sim_bridge maze_referee_agreement --games 50

Seeded games of the scripted demonstrator on a noisy board (``--dynamics-noise``, m/s^2: falls and,
with a stricter ``--stuck-timeout`` than the cell's 10 s, stuck marbles; both referees use it), the
person's hand holding a failed marble off the board for ``--hand-time`` before putting it back.
Every camera frame is rendered by the simulator's renderer and tracked by the real vision core
(:class:`~lfo_vision.tracker.BlobTracker`, configured from ``config/maze/vision.yaml`` as
``blob_tracker`` is), and the referee core (:class:`~lfo_primitives_ros.maze.referee.MazeReferee`,
as the ``referee`` node runs it) judges the tracker's estimates, with the camera frames as its
clock. Its events are matched, kind by kind, to the simulator's (``/sim/maze/game_events`` in a
live cell): each ground-truth event to the nearest unmatched one of the referee within
``--tolerance``; a referee event left over is an extra. Prints a table per kind (ground truth,
referee, matched, the largest time difference, extras) and the task criterion's totals from both;
exit code 0 when every goal, fall and stuck marble is matched and nothing is extra, 1 otherwise.
"""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Iterable, Sequence
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field

import cv2
import numpy as np

from lfo_msgs_py.config import resolve_config_path
from lfo_msgs_py.values import GameEvent, GameEventKind
from lfo_primitives_ros.framework.games import GameTally
from lfo_primitives_ros.maze.layout import Layout, load_layout
from lfo_primitives_ros.maze.referee import MazeReferee, RefereeParams
from lfo_sim_bridge.camera import CameraModel
from lfo_sim_bridge.maze.cell import CellParams
from lfo_sim_bridge.maze.game import HandParams
from lfo_sim_bridge.maze.physics import MarbleParams
from lfo_sim_bridge.maze.play import DemonstratedGame, play_demonstration
from lfo_sim_bridge.maze.render import MazeRenderer, RenderParams
from lfo_vision.config import load_tracker_params
from lfo_vision.lens import Lens
from lfo_vision.tracker import BlobTracker, TrackerParams

__all__ = ['JUDGED', 'Agreement', 'GameSetup', 'JudgedGame', 'judge', 'judge_game', 'match']

JUDGED = (GameEventKind.GOAL, GameEventKind.FELL, GameEventKind.STUCK)
"""The kinds every one of which must be matched (the task criterion counts them)."""
_KINDS = (GameEventKind.STARTED, *JUDGED, GameEventKind.RESUMED, GameEventKind.ABORTED)
_AFTER_S = 1.0
"""The clock runs on this long after the game's end, as the board's joint states go on after a goal."""


@dataclass(frozen=True, kw_only=True)
class GameSetup:
    """One simulated game and everything the camera, the tracker and the referee are configured with."""

    layout: Layout
    seed: int
    cell: CellParams
    referee: RefereeParams
    tracker: TrackerParams
    render: RenderParams = field(default_factory=RenderParams)
    camera: CameraModel = field(default_factory=CameraModel)
    plan: str = ''
    """The layout's demonstration plan played (empty: its first)."""


@dataclass(frozen=True, kw_only=True)
class JudgedGame:
    """One game's events as the simulator judged them (``truth``) and as the referee did from the camera."""

    truth: list[GameEvent]
    judged: list[GameEvent]
    frames: int
    rejected: int


def judge(setup: GameSetup, game: DemonstratedGame) -> JudgedGame:
    """The referee's events for a played game, from its camera frames rendered, tracked and judged."""
    rng = np.random.default_rng(setup.seed + 1)
    renderer = MazeRenderer(setup.layout, setup.camera, setup.render, rng)
    tracker = BlobTracker(setup.tracker, Lens(setup.camera.matrix))
    referee = MazeReferee(setup.layout, setup.referee)
    judged: list[GameEvent] = []
    for frame in game.frames:
        judged += referee.on_time(frame.stamp_ns)
        image = renderer.render(frame.tilt, (frame.x, frame.y) if frame.on_board else None)
        for state in tracker.process(image, frame.stamp_ns).states:
            judged += referee.on_sighting(state)
    judged += referee.on_time(game.events[-1].stamp_ns + round(_AFTER_S * 1e9))
    return JudgedGame(truth=game.events, judged=judged, frames=len(game.frames), rejected=sum(referee.rejected.values()))


def judge_game(setup: GameSetup) -> JudgedGame:
    """Play the game of ``setup`` and judge it from its camera frames."""
    cv2.setNumThreads(1)
    return judge(setup, play_demonstration(setup.layout, seed=setup.seed, cell=setup.cell, plan=setup.plan))


@dataclass
class Agreement:
    """Per kind: events of the ground truth and of the referee, those matched, their largest |dt|, extras."""

    truth: dict[GameEventKind, int] = field(default_factory=lambda: dict.fromkeys(_KINDS, 0))
    judged: dict[GameEventKind, int] = field(default_factory=lambda: dict.fromkeys(_KINDS, 0))
    matched: dict[GameEventKind, int] = field(default_factory=lambda: dict.fromkeys(_KINDS, 0))
    max_dt_s: dict[GameEventKind, float] = field(default_factory=lambda: dict.fromkeys(_KINDS, 0.0))
    misses: list[str] = field(default_factory=list)
    """Ground-truth events with no match, and extra events of the referee, described."""

    @property
    def holds(self) -> bool:
        """Every goal, fall and stuck marble matched, and no event of any kind extra."""
        return (all(self.matched[k] == self.truth[k] for k in JUDGED)
                and all(self.judged[k] == self.matched[k] for k in _KINDS))

    def add(self, truth: Sequence[GameEvent], judged: Sequence[GameEvent], *, tolerance_s: float, label: str) -> None:
        for kind in _KINDS:
            wanted = [e for e in truth if e.kind is kind]
            offered = [e for e in judged if e.kind is kind]
            self.truth[kind] += len(wanted)
            self.judged[kind] += len(offered)
            for event in wanted:
                nearest = min(offered, key=lambda e: abs(e.stamp_ns - event.stamp_ns), default=None)
                dt_s = abs(nearest.stamp_ns - event.stamp_ns) / 1e9 if nearest is not None else float('inf')
                if nearest is None or dt_s > tolerance_s:
                    self.misses.append(f'{label}: {kind.value} at {event.stamp_ns / 1e9:.3f} s not judged'
                                       + (f' (nearest {dt_s:+.3f} s)' if nearest is not None else ''))
                    continue
                offered.remove(nearest)
                self.matched[kind] += 1
                self.max_dt_s[kind] = max(self.max_dt_s[kind], dt_s)
            self.misses += [f'{label}: extra {kind.value} at {e.stamp_ns / 1e9:.3f} s ({e.detail})' for e in offered]

    def table(self) -> str:
        lines = [f'{"kind":<9} {"ground truth":>12} {"referee":>8} {"matched":>8} {"max |dt| (s)":>13} {"extras":>7}']
        for kind in _KINDS:
            lines.append(f'{kind.value:<9} {self.truth[kind]:12d} {self.judged[kind]:8d} {self.matched[kind]:8d} '
                         f'{self.max_dt_s[kind]:13.3f} {self.judged[kind] - self.matched[kind]:7d}')
        return '\n'.join(lines)


def match(games: Iterable[JudgedGame], *, tolerance_s: float) -> Agreement:
    agreement = Agreement()
    for i, game in enumerate(games):
        agreement.add(game.truth, game.judged, tolerance_s=tolerance_s, label=f'game {i + 1}')
    return agreement


def _criterion(events: Iterable[GameEvent]) -> str:
    tally = GameTally()
    for event in events:
        tally.on_event(event)
    records = tally.records
    return (f'{len(records)} games, {sum(r.completed for r in records)} completed, {sum(r.falls for r in records)} falls, '
            f'{sum(r.stuck for r in records)} stuck, total cost {sum(r.cost_s for r in records):.2f} s')


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog='maze_referee_agreement', description=__doc__.split('\n\n')[0])
    parser.add_argument('--games', type=int, default=50)
    parser.add_argument('--seed', type=int, default=0, help='game i is simulated with seed + i')
    parser.add_argument('--dynamics-noise', type=float, default=2.0,
                        help='standard deviation (m/s^2) of random accelerations of the marble: the failures')
    parser.add_argument('--stuck-timeout', type=float, default=5.0,
                        help='seconds without progress that make a stuck marble, for both referees')
    parser.add_argument('--hand-time', type=float, default=2.0, help="seconds the hand holds a failed marble (maze_sim's)")
    parser.add_argument('--tolerance', type=float, default=0.2, help='largest time difference (s) of a match')
    parser.add_argument('--jobs', type=int, default=2, help='games judged at once, one process each')
    parser.add_argument('--layout', default='maze/layouts/serpentine.yaml',
                        help='layout file; a relative path is looked up in the installed config directory')
    parser.add_argument('--vision', default='maze/vision.yaml', help="blob_tracker's parameter file")
    parser.add_argument('--verbose', action='store_true', help='list every unmatched and extra event')
    args = parser.parse_args(argv)
    if args.games < 1 or args.jobs < 1:
        parser.error('--games and --jobs must be at least 1')
    layout = load_layout(resolve_config_path(args.layout))
    tracker = load_tracker_params(resolve_config_path(args.vision))
    rules = RefereeParams(stuck_timeout_s=args.stuck_timeout)
    cell = CellParams(marble=MarbleParams(acceleration_noise=args.dynamics_noise), referee=rules,
                      hand=HandParams(time_s=args.hand_time, short_of_goal=True))
    setups = [GameSetup(layout=layout, seed=args.seed + i, cell=cell, referee=rules, tracker=tracker)
              for i in range(args.games)]
    started = time.perf_counter()
    games: list[JudgedGame] = []
    with ProcessPoolExecutor(max_workers=args.jobs) as pool:
        for game in pool.map(judge_game, setups):
            games.append(game)
            failures = ', '.join(f'{sum(e.kind is kind for e in game.truth)} {kind.value}' for kind in JUDGED[1:])
            print(f'game {len(games)}/{args.games}: {failures}; {time.perf_counter() - started:.0f} s', file=sys.stderr,
                  flush=True)
    wall = time.perf_counter() - started
    agreement = match(games, tolerance_s=args.tolerance)
    frames = sum(g.frames for g in games)
    print(f'{args.games} games (seeds {args.seed}-{args.seed + args.games - 1}), dynamics noise {args.dynamics_noise:g} m/s^2, '
          f'stuck after {args.stuck_timeout:g} s, hand {args.hand_time:g} s: {frames} camera frames rendered, tracked '
          f'and judged in {wall:.0f} s; {sum(g.rejected for g in games)} estimates rejected')
    print(agreement.table())
    print(f'ground truth: {_criterion(e for g in games for e in g.truth)}')
    print(f'referee:      {_criterion(e for g in games for e in g.judged)}')
    if args.verbose or not agreement.holds:
        print('\n'.join(agreement.misses))
    print(f"agreement within {args.tolerance:g} s: {'yes' if agreement.holds else 'NO'}")
    return 0 if agreement.holds else 1


if __name__ == '__main__':
    sys.exit(main())
