"""The maze agent's games through the live graph beside the in-process harness's, on the same board and noise.

    source scripts/env.sh && python benchmarks/live_vs_harness.py [--games 20] [--dynamics-noise 0] [--database DB]
    source scripts/env.sh && python benchmarks/live_vs_harness.py --hogs 2   # beside two CPU-bound processes

The harness (``maze_experiment``'s games: the same core objects as the graph, deciding from the true
marble state, each game a fresh cell with seed ``seed + i``) and the live agent cell (``cell maze_agent``
as processes in real time, its games judged by the referee from vision) each play ``--games`` games
with the observation-only agent of ``--database`` (default ``var/maze/observed.db``, ``make run``'s).
Printed: both tables, the mean costs and their difference (goal: within 10 %), the failures and
their counting noise (two Poisson counts differ by chance up to about twice the root of their sum),
and for the live games what could make them differ: the simulator's own judgement of them
(``/sim/maze/game_events``) beside the referee's, the tracker's marble against the simulator's at the
same stamp (vision noise), the camera frame to tilt command latency, the frames lost to the
tracker, the simulator's speed against real time (a loaded machine slows it) and the load.
``--hogs N`` starts N CPU-bound processes (``while True: pass``) beside the live cell, as a busy robot PC
would have, and the driver's link outages (from its diagnostics) are printed: the goal is none.
"""

from __future__ import annotations

import argparse
import contextlib
import dataclasses
import io
import math
import subprocess
import sys
import time
from collections.abc import Callable, Iterator
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

from _live_cell import FramePath, LiveCell, load, summary  # noqa: E402

from lfo_msgs_py import codecs, topics  # noqa: E402
from lfo_msgs_py.config import resolve_config_path  # noqa: E402
from lfo_msgs_py.ros.endpoints import envelope_subscription, subscription  # noqa: E402
from lfo_msgs_py.values import GameEvent  # noqa: E402
from lfo_primitives_ros.framework.database import PrimitiveDatabase  # noqa: E402
from lfo_primitives_ros.framework.games import GameRecord, GameTally, format_table  # noqa: E402
from lfo_primitives_ros.framework.stepping import AgentLoop  # noqa: E402
from lfo_primitives_ros.maze.layout import load_layout  # noqa: E402
from lfo_sim_bridge.maze.cell import CellParams  # noqa: E402
from lfo_sim_bridge.maze.experiment import play_games  # noqa: E402
from lfo_sim_bridge.maze.physics import MarbleParams  # noqa: E402
from lfo_sim_bridge.maze.play import maze_agent  # noqa: E402

LAYOUT = 'maze/layouts/serpentine.yaml'
_START_TIMEOUT_S = 600.0
_GAME_TIMEOUT_S = 900.0
"""Wall time a live game may take at most: its 300 s abort on a simulator slowed to half real time, and the hand."""


def harness(database: Path, games: int, seed: int, noise: float,
            loop: Callable[[AgentLoop], AgentLoop] = lambda loop: loop) -> list[GameRecord]:
    """The harness's games; ``loop`` may put something between the agent and the board (command_stalls.py)."""
    layout = load_layout(resolve_config_path(LAYOUT))
    with PrimitiveDatabase(database, task='maze') as db:
        points = db.snapshot()
    agent = maze_agent(points, layout, resolve_config_path('maze/agent.yaml'))
    agent = dataclasses.replace(agent, loop=loop(agent.loop))
    rows = play_games(layout, agent, games=games, seed=seed, out=io.StringIO(),
                      cell=CellParams(marble=MarbleParams(acceleration_noise=noise)))
    return [GameRecord(game=int(r['game']), time_s=float(r['time_s']), falls=int(r['falls']), stuck=int(r['stuck']),
                       completed=bool(r['completed'])) for r in rows]


class LiveGames:
    """What this process sees of the live cell's games: both judgements, vision against ground truth, the sim's speed."""

    def __init__(self, node: object) -> None:
        self.referee, self.simulator = GameTally(), GameTally()
        self.link: dict[str, str] = {}
        """The driver's link figures, as its diagnostics last gave them (outages, scheduling)."""
        self.board: dict[str, str] = {}
        """The driver's board figures (watchdog_holds: no command for its command timeout, the board held)."""
        self.position_error_mm: list[float] = []
        self.velocity_error_mm_s: list[float] = []
        self._truth: dict[int, tuple[float, float, float, float]] = {}
        self._first: tuple[int, float] | None = None
        self._last: tuple[int, float] | None = None
        self.playing = False
        """The referee has seen a game start."""
        envelope_subscription(node, topics.MAZE_GAME_EVENTS, GameEvent, self._on_game_event)
        envelope_subscription(node, topics.SIM_GAME_EVENTS, GameEvent, self.simulator.on_event)
        subscription(node, topics.sim_object_topic('marble'), self._on_truth)
        subscription(node, topics.vision_topic('marble'), self._on_estimate)
        subscription(node, topics.DIAGNOSTICS, self._on_diagnostics)

    def _on_game_event(self, event: GameEvent) -> None:
        self.playing = True
        self.referee.on_event(event)

    def _on_diagnostics(self, array: object) -> None:
        for status in array.status:  # type: ignore[attr-defined]
            if status.name == 'maze_driver: link':
                self.link = {kv.key: kv.value for kv in status.values}
            if status.name == 'maze_driver: board':
                self.board = {kv.key: kv.value for kv in status.values}

    def _on_truth(self, msg: object) -> None:
        state = codecs.object_state_from_msg(msg)
        self._truth[state.stamp_ns] = (state.x, state.y, state.vx, state.vy)
        self._last = (state.stamp_ns, time.monotonic())
        self._first = self._first or self._last
        if len(self._truth) > 600:
            del self._truth[min(self._truth)]

    def _on_estimate(self, msg: object) -> None:
        state = codecs.object_state_from_msg(msg)
        truth = self._truth.get(state.stamp_ns)
        if truth is not None:
            self.position_error_mm.append(math.hypot(state.x - truth[0], state.y - truth[1]) * 1e3)
            self.velocity_error_mm_s.append(math.hypot(state.vx - truth[2], state.vy - truth[3]) * 1e3)

    @property
    def real_time_factor(self) -> float:
        if self._first is None or self._last is None or self._last[1] <= self._first[1]:
            return math.nan
        return (self._last[0] - self._first[0]) / 1e9 / (self._last[1] - self._first[1])


@contextlib.contextmanager
def cpu_hogs(count: int) -> Iterator[None]:
    """``count`` processes that only burn CPU, stopped (by their ids) when the block ends."""
    hogs = [subprocess.Popen([sys.executable, '-c', 'while True: pass']) for _ in range(count)]
    try:
        yield
    finally:
        for hog in hogs:
            hog.kill()
            hog.wait()


def live(database: Path, games: int, seed: int, noise: float, hogs: int) -> tuple[LiveGames, FramePath, str, str]:
    sim = {'games': games, 'dynamics_noise': noise, 'seed': seed}
    nodes = {'primitive_selector': {'database': str(database)}, 'game_report': {'games': 0}}
    with (cpu_hogs(hogs),
          LiveCell(node_name='live_vs_harness', domain_id=105, cell='maze_agent', sim=sim, nodes=nodes) as cell):
        watched = LiveGames(cell.node)
        path = FramePath(cell.node, watched=topics.vision_topic('marble'), command=topics.MAZE_TILT_COMMANDS)
        before = load()
        # Nine processes starting beside CPU-bound ones take minutes before the first game.
        cell.spin_until_seen(lambda: watched.playing, timeout=_START_TIMEOUT_S)
        for played in range(1, games + 1):  # a line per game, so a long run shows how it goes
            cell.spin_until_seen(lambda played=played: len(watched.referee.records) >= played, timeout=_GAME_TIMEOUT_S)
            print(format_table(watched.referee.records[-1:], header=False, total=False), flush=True)
        after = load()
    return watched, path, before, after


def _mean_cost(records: list[GameRecord]) -> float:
    return sum(r.cost_s for r in records) / len(records)


def _failures(records: list[GameRecord]) -> int:
    return sum(r.falls + r.stuck + (not r.completed) for r in records)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--games', type=int, default=20)
    parser.add_argument('--seed', type=int, default=0)
    parser.add_argument('--dynamics-noise', type=float, default=0.0,
                        help="random accelerations of the marble (m/s^2), maze_sim's dynamics_noise (config/maze/sim.yaml: 0)")
    parser.add_argument('--database', type=Path, default=ROOT / 'var' / 'maze' / 'observed.db')
    parser.add_argument('--hogs', type=int, default=0, help='CPU-bound processes to run beside the live cell')
    args = parser.parse_args()
    if not args.database.exists():
        parser.error(f'{args.database} does not exist: make var/maze/observed.db (or make run) builds it')
    print(f'{args.games} games each, dynamics noise {args.dynamics_noise:g} m/s^2, database {args.database}, '
          f'{args.hogs} CPU-bound processes beside the live cell', flush=True)
    started = time.monotonic()
    in_process = harness(args.database, args.games, args.seed, args.dynamics_noise)
    print(f'harness ({time.monotonic() - started:.0f} s wall):\n{format_table(in_process)}', flush=True)
    watched, path, before, after = live(args.database, args.games, args.seed, args.dynamics_noise, args.hogs)
    graph = watched.referee.records[:args.games]
    print(f'live graph, judged by the referee from vision:\n{format_table(graph)}')
    print(f'live graph, as the simulator judged the same games:\n{format_table(watched.simulator.records[:args.games])}')
    cost_h, cost_l = _mean_cost(in_process), _mean_cost(graph)
    fail_h, fail_l = _failures(in_process), _failures(graph)
    print(f'mean cost: harness {cost_h:.2f} s, live {cost_l:.2f} s ({(cost_l - cost_h) / cost_h * 100:+.1f} %; goal within 10 %)')
    print(f'failures (falls + stuck + not completed): harness {fail_h}, live {fail_l} '
          f'(counting noise about {2 * math.sqrt(fail_h + fail_l):.1f})')
    print(summary('vision: marble position error', watched.position_error_mm, 'mm'))
    print(summary('vision: marble velocity error', watched.velocity_error_mm_s, 'mm/s'))
    print(path.report())
    print(f"driver's link: {watched.link.get('outages', '?')} outages (goal: none), link thread "
          f"{watched.link.get('scheduling', '?')}, {watched.link.get('lost_frames', '?')} frames lost; "
          f"{watched.board.get('watchdog_holds', '?')} holds for want of a command (command_timeout_s)")
    print(f'simulator at {watched.real_time_factor:.3f}x real time; {before} at the start, {after} at the end')
    return 0


if __name__ == '__main__':
    sys.exit(main())
