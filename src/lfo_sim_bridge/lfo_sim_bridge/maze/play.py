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
from pathlib import Path

import numpy as np

from lfo_msgs_py.values import ActivePrimitive, GameEvent, GameEventKind, TiltCommand
from lfo_primitives_ros.framework.agent import Agent, agent_from_parameters
from lfo_primitives_ros.framework.database import PointSet
from lfo_primitives_ros.framework.games import GameRecord, GameTally
from lfo_primitives_ros.framework.stepping import AgentLoop, RunningPrimitive
from lfo_primitives_ros.maze.controllers import controller_maker
from lfo_primitives_ros.maze.driver import Mode
from lfo_primitives_ros.maze.layout import Layout
from lfo_primitives_ros.maze.task import KINDS, BoardSight, Observation
from lfo_sim_bridge.maze.cell import CellParams
from lfo_sim_bridge.maze.demonstrator import Demonstrator, DemonstratorParams, Intent
from lfo_sim_bridge.maze.in_process import InProcessMaze

__all__ = ['AgentGame', 'CameraFrame', 'DemonstratedGame', 'maze_agent', 'play_agent', 'play_demonstration']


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
                       params: DemonstratorParams | None = None, cell: CellParams | None = None,
                       plan: str = '') -> DemonstratedGame:
    """One game of the layout's first plan, or of ``plan``; while a hand holds the marble (``cell.hand``) the player
    lets go of the knobs."""
    maze = InProcessMaze(layout, seed=seed, cell=cell)
    maze.level()
    maze.set_mode(Mode.TELEOP)
    player = Demonstrator(layout, params or DemonstratorParams(), np.random.default_rng(seed + 1000),
                          plan=plan)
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
    primitives: list[RunningPrimitive]
    """Every primitive the agent ran: its decision, the state it began in, how it ended."""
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


def maze_agent(points: PointSet, layout: Layout, path: Path, *, practising: bool = False) -> Agent:
    """The maze agent its parameter file describes, on ``layout``, as the graph's nodes build it (selecting from no
    point across a wall, none whose way from the marble passes over a hole)."""
    return agent_from_parameters(points, path, kinds=KINDS, make_controller=controller_maker(layout), practising=practising,
                                 reachable=BoardSight(layout))


def play_agent(layout: Layout, loop: AgentLoop, *, seed: int, camera_rate_hz: float = 60.0,
               cell: CellParams | None = None,
               watch: Callable[[ActivePrimitive | GameEvent], None] | None = None) -> AgentGame:
    """One game of the agent, deciding at every camera frame from the marble's state as the cell's camera
    sees it (the true state unless ``cell.camera`` gives its calibration an error; no vision).

    ``loop`` is the agent's selector and controllers stepped as the graph steps them
    (:class:`~lfo_primitives_ros.framework.stepping.AgentLoop`). ``watch`` sees every decision and
    game event as they happen, as a learner watching the cell's topics would (it may give the
    executive a new selector).
    """
    maze = InProcessMaze(layout, seed=seed, cell=cell)
    maze.level()
    maze.set_mode(Mode.AGENT)
    periods_per_frame = round(1.0 / camera_rate_hz / maze.cell.period_s)
    events = [maze.cell.start_game()]
    loop.reset(events[0].stamp_ns)
    if watch is not None:
        watch(events[0])
    max_command = 0.0
    started = time.perf_counter()
    while events[-1].kind not in (GameEventKind.GOAL, GameEventKind.ABORTED):
        for event in maze.step():
            events.append(event)
            if event.kind in (GameEventKind.FELL, GameEventKind.STUCK):
                loop.stop(event.stamp_ns)
            if watch is not None:
                watch(event)
        if maze.cell.periods % periods_per_frame or not maze.cell.marble_on_board:
            continue  # between frames, or a hand holds the marble
        s = maze.cell.seen_marble()
        obs = Observation(round(maze.time_s * 1e9), s.x, s.y, s.vx, s.vy, *maze.driver.tilt)
        step = loop.step(obs)
        if step.decision is not None and watch is not None:
            watch(step.decision)
        if isinstance(step.command, TiltCommand):
            max_command = max(max_command, abs(step.command.x), abs(step.command.y))
            maze.driver.command_tilt(step.command.x, step.command.y)
    return AgentGame(events=events, primitives=list(loop.primitives), max_command=max_command,
                     wall_s=time.perf_counter() - started)
