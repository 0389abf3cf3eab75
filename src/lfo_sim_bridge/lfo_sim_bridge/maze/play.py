"""One game of the scripted demonstrator in one process, recorded as the camera would see it.

The cell, the real driver in teleop mode and the demonstrator on the knobs, exactly as a
demonstration is played in the node graph; what comes back is the game's events, the
demonstrator's intents, and the ground truth at every camera frame. Tests of the demonstrator and
of vision, and the benchmarks, all play their games through here.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from lfo_msgs_py.values import ActivePrimitive, GameEvent, GameEventKind, PrimitiveOutcome
from lfo_primitives_ros.framework.executive import Executive
from lfo_primitives_ros.framework.games import GameRecord, GameTally
from lfo_primitives_ros.maze.controllers import PrimitiveController
from lfo_primitives_ros.maze.driver import Mode
from lfo_primitives_ros.maze.layout import Layout
from lfo_primitives_ros.maze.task import Observation
from lfo_sim_bridge.maze.cell import CellParams
from lfo_sim_bridge.maze.demonstrator import Demonstrator, DemonstratorParams, Intent
from lfo_sim_bridge.maze.in_process import InProcessMaze

__all__ = ['AgentGame', 'CameraFrame', 'DemonstratedGame', 'play_agent', 'play_demonstration']


@dataclass(frozen=True, slots=True)
class CameraFrame:
    """Ground truth when a camera frame is taken."""

    stamp_ns: int
    tilt: tuple[float, float]
    x: float
    y: float
    vx: float
    vy: float
    on_board: bool = True
    """False while a hand holds the marble: the camera does not see it."""


@dataclass(frozen=True, kw_only=True)
class DemonstratedGame:
    events: list[GameEvent]
    intents: list[Intent]
    frames: list[CameraFrame]
    wall_s: float

    @property
    def duration_s(self) -> float:
        return (self.events[-1].stamp_ns - self.events[0].stamp_ns) / 1e9


def play_demonstration(layout: Layout, *, seed: int, camera_rate_hz: float = 60.0,
                       params: DemonstratorParams | None = None, cell: CellParams | None = None) -> DemonstratedGame:
    """One game; while a hand holds the marble (``cell.hand``) the player lets go of the knobs."""
    maze = InProcessMaze(layout, seed=seed, cell=cell)
    maze.level()
    maze.set_mode(Mode.TELEOP)
    player = Demonstrator(layout, params or DemonstratorParams(), np.random.default_rng(seed + 1000))
    periods_per_frame = round(1.0 / camera_rate_hz / maze.cell.period_s)
    events = [maze.cell.start_game()]
    player.restart(maze.time_s)
    frames = []
    started = time.perf_counter()
    while events[-1].kind not in (GameEventKind.GOAL, GameEventKind.ABORTED):
        maze.cell.board.knobs = list(player.knobs(maze.time_s, maze.cell.physics.state,
                                                  on_board=maze.cell.marble_on_board))
        for event in maze.step():
            events.append(event)
            if event.kind is GameEventKind.RESUMED:
                player.resume_at(maze.time_s, event.x, event.y)
        if maze.cell.periods % periods_per_frame == 0:
            s = maze.cell.physics.state
            frames.append(CameraFrame(round(maze.time_s * 1e9), maze.cell.board.tilt, s.x, s.y, s.vx, s.vy,
                                      maze.cell.marble_on_board))
    return DemonstratedGame(events=events, intents=list(player.intents), frames=frames,
                            wall_s=time.perf_counter() - started)


@dataclass(frozen=True, kw_only=True)
class AgentGame:
    events: list[GameEvent]
    primitives: list[tuple[int, str, str, tuple[float, float]]]
    """(start stamp_ns, kind, how it ended, where it began) of every primitive the agent ran."""
    max_command: float
    """The largest tilt (rad) any controller commanded."""
    wall_s: float

    @property
    def duration_s(self) -> float:
        return (self.events[-1].stamp_ns - self.events[0].stamp_ns) / 1e9

    @property
    def record(self) -> GameRecord:
        """The game as the task criterion counts it (time, falls, stuck, penalties)."""
        tally = GameTally()
        for event in self.events:
            tally.on_event(event)
        return tally.records[-1]


def play_agent(layout: Layout, executive: Executive, controllers: dict[str, PrimitiveController], *, seed: int,
               camera_rate_hz: float = 60.0, cell: CellParams | None = None,
               watch: Callable[[ActivePrimitive | GameEvent], None] | None = None) -> AgentGame:
    """One game of the agent, deciding at every camera frame from the true state (no vision).

    ``watch`` sees every decision and game event as they happen, as a learner watching the cell's
    topics would (it may give the executive a new selector).
    """
    maze = InProcessMaze(layout, seed=seed, cell=cell)
    maze.level()
    maze.set_mode(Mode.AGENT)
    periods_per_frame = round(1.0 / camera_rate_hz / maze.cell.period_s)
    events = [maze.cell.start_game()]
    executive.stop()
    if watch is not None:
        watch(events[0])
    primitives: list[tuple[int, str, str, tuple[float, float]]] = []
    running: PrimitiveController | None = None
    max_command = 0.0
    started = time.perf_counter()
    while events[-1].kind not in (GameEventKind.GOAL, GameEventKind.ABORTED):
        for event in maze.step():
            events.append(event)
            if event.kind in (GameEventKind.FELL, GameEventKind.STUCK):
                executive.stop()
                running = None
            if watch is not None:
                watch(event)
        if maze.cell.periods % periods_per_frame or not maze.cell.marble_on_board:
            continue  # between frames, or a hand holds the marble
        s = maze.cell.physics.state
        obs = Observation(round(maze.time_s * 1e9), s.x, s.y, s.vx, s.vy, *maze.driver.tilt)
        decision = executive.update(obs.stamp_ns, obs.state)
        executive.ended.clear()  # nobody to report time-outs to here
        if decision is not None:
            if watch is not None:
                watch(decision)
            running = controllers[decision.kind]
            running.begin(obs, decision.sub_goal)
            primitives.append((obs.stamp_ns, decision.kind, 'running', (obs.x, obs.y)))
        if running is None:
            continue
        command, result, detail = running.step(obs)
        max_command = max(max_command, abs(command.x), abs(command.y))
        maze.driver.command_tilt(command.x, command.y)
        if result is not None and executive.active is not None:
            executive.on_outcome(PrimitiveOutcome(stamp_ns=obs.stamp_ns, sequence=executive.active.sequence,
                                                  kind=running.kind, result=result, detail=detail))
            primitives[-1] = (*primitives[-1][:2], detail, primitives[-1][3])
            running = None
    return AgentGame(events=events, primitives=primitives, max_command=max_command,
                     wall_s=time.perf_counter() - started)
