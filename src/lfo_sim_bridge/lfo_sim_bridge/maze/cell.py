"""The simulated maze cell: motor board, marble, referee and the person's hand advanced together, one board period at a time.

One period is one STATUS frame of the motor board (1/240 s) and five marble steps (1/1200 s).
After a failure the hand holds the marble off the board for ``hand.time_s`` (the marble is not
advanced, and :attr:`SimulatedMazeCell.marble_on_board` is false, so a camera does not see it),
then puts it back where the referee says.
The host's bytes go in through :meth:`SimulatedMazeCell.receive`; each :meth:`step` returns the
next STATUS frame's bytes and the game events of that period. Nothing here knows about ROS, pseudo
terminals or wall time, so the ``maze_sim`` node, the tests and the experiment harness run the same
cell and get the same result for the same seed.

A camera sees the marble through its calibration; :attr:`CellParams.camera` is that calibration's
error (none by default), and :meth:`SimulatedMazeCell.seen_marble` the marble where a camera so
calibrated puts it: what the in-process agent decides from, and where ``maze_sim`` draws it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from lfo_msgs_py.values import GameEvent
from lfo_primitives_ros.devices.framing import FrameDecoder
from lfo_primitives_ros.maze.board_protocol import BOARD_FORMAT, BoardCommand, encode_status
from lfo_primitives_ros.maze.layout import Layout
from lfo_primitives_ros.maze.referee import RefereeParams
from lfo_sim_bridge.maze.board import BoardParams, SimulatedMotorBoard
from lfo_sim_bridge.maze.game import GameReferee, HandParams
from lfo_sim_bridge.maze.physics import MarbleParams, MarblePhysics, MarbleState

__all__ = ['CameraError', 'CellParams', 'SimulatedMazeCell']


@dataclass(frozen=True, kw_only=True)
class CameraError:
    """A camera calibration's error on the board plane: a similarity from true to seen positions.

    A board's camera is calibrated from markers at the board's surface while the marble's centre
    rides a radius above it, markers are placed by hand, and the camera is not quite square to the
    board: what the vision reports is off by a small shift, scale and rotation about the board's centre.
    """

    offset_m: tuple[float, float] = (0.0, 0.0)
    scale_error: float = 0.0
    """Seen distances from the centre are (1 + scale_error) times the true ones."""
    rotation_rad: float = 0.0

    def __post_init__(self) -> None:
        if len(self.offset_m) != 2 or not all(math.isfinite(v) for v in (*self.offset_m, self.scale_error,
                                                                          self.rotation_rad)):
            raise ValueError(f'a camera error must be finite (offset two numbers), got {self}')
        if not -0.5 < self.scale_error < 0.5:
            raise ValueError(f'scale_error {self.scale_error} is no calibration error, but another board')

    def seen(self, state: MarbleState) -> MarbleState:
        """The marble's state as the mis-calibrated camera reports it (velocity by the same linear map)."""
        if self == _NO_CAMERA_ERROR:
            return state
        k = 1.0 + self.scale_error
        c, s = k * math.cos(self.rotation_rad), k * math.sin(self.rotation_rad)
        ox, oy = self.offset_m
        return MarbleState(c * state.x - s * state.y + ox, s * state.x + c * state.y + oy,
                           c * state.vx - s * state.vy, s * state.vx + c * state.vy)


_NO_CAMERA_ERROR = CameraError()


@dataclass(frozen=True, kw_only=True)
class CellParams:
    marble: MarbleParams = field(default_factory=MarbleParams)
    board: BoardParams = field(default_factory=BoardParams)
    referee: RefereeParams = field(default_factory=RefereeParams)
    hand: HandParams = field(default_factory=HandParams)
    camera: CameraError = field(default_factory=CameraError)


class SimulatedMazeCell:
    def __init__(self, layout: Layout, params: CellParams, *, seed: int) -> None:
        rng = np.random.default_rng(seed)
        self.layout = layout
        self.params = params
        self.period_s = 1.0 / params.board.status_rate_hz
        self.substeps = max(1, round(self.period_s / params.marble.step_s))
        if abs(self.substeps * params.marble.step_s - self.period_s) > 1e-9:
            raise ValueError(
                f'the marble step {params.marble.step_s} s must divide the board period {self.period_s} s'
            )
        self.board = SimulatedMotorBoard(params.board, rng)
        self.physics = MarblePhysics(layout, params.marble, rng)
        self.referee = GameReferee(layout, params.referee, params.hand)
        self._hand_periods = round(params.hand.time_s / self.period_s)
        self._put_back: tuple[int, float, float] | None = None
        """While the hand holds the marble: the period it puts it back in, and where."""
        self._decoder = FrameDecoder(BOARD_FORMAT)
        self.periods = 0
        self.stale_answers = 0
        """Answers :meth:`receive_answer` ignored: to a frame already answered, or to an older one."""
        self._answer_acts = False

    @property
    def time_s(self) -> float:
        """Simulated time: whole board periods since power-up."""
        return self.periods * self.period_s

    @property
    def marble_on_board(self) -> bool:
        """Whether the marble is where a camera sees it: on the board during a game, not in the hand.

        Before the first game and after a game's end the person has it (out of the goal, to the start).
        """
        return self.referee.running and self._put_back is None

    def seen_marble(self) -> MarbleState:
        """The marble where the cell's camera, with its calibration error, sees it."""
        return self.params.camera.seen(self.physics.state)

    @property
    def link_errors(self) -> int:
        return self._decoder.dropped

    def receive(self, data: bytes) -> None:
        """Bytes from the host (the driver) to the board."""
        frames = self._decoder.feed(data)
        if frames:
            now_s = self.time_s
            for frame in frames:
                self.board.receive(frame, now_s)

    def receive_answer(self, data: bytes) -> bool:
        """Bytes from the host while the cell waits, in lockstep, for the answer to its last STATUS frame.

        Only the first COMMAND answering that frame acts. A frame sent again because the host seemed
        not to have read it may be answered twice, the second answer arriving while the next frame
        is out; letting it act would make what the board does depend on when bytes arrived. True
        once the last frame is answered.
        """
        board = self.board
        for frame in self._decoder.feed(data):
            if isinstance(frame, BoardCommand):
                self._answer_acts = frame.answers == board.last_sent_seq and board.last_answered != board.last_sent_seq
                self.stale_answers += not self._answer_acts
            if self._answer_acts:  # a ZERO goes with the COMMAND it follows
                board.receive(frame, self.time_s)
        return board.last_answered == board.last_sent_seq

    def start_game(self) -> GameEvent:
        self._put_back = None
        self.physics.place(*self.layout.start)
        return self.referee.start(self.time_s)

    def step(self) -> tuple[bytes, list[GameEvent]]:
        """Advance one board period; the STATUS frame to send and the period's game events."""
        self.periods += 1
        now_s = self.time_s
        board, physics = self.board, self.physics
        before = board.tilt
        board.advance(self.period_s, now_s)
        if self._put_back is not None:
            return encode_status(board.status(now_s)), self._hand(now_s)
        fell = physics.advance(before, board.tilt, self.substeps)
        events, resume = self.referee.update(now_s, physics.x, physics.y, fell)
        if resume is not None:
            if self._hand_periods:
                self._put_back = (self.periods + self._hand_periods, *resume)
            else:
                physics.place(*resume)
                events.append(self.referee.resume(now_s, *resume))
        return encode_status(board.status(now_s)), events

    def _hand(self, now_s: float) -> list[GameEvent]:
        """The hand holds the marble until its time is up, then puts it back at rest: the game resumes."""
        assert self._put_back is not None
        due, x, y = self._put_back
        if self.periods < due:
            return []
        self._put_back = None
        self.physics.place(x, y)
        return [self.referee.resume(now_s, x, y)]
