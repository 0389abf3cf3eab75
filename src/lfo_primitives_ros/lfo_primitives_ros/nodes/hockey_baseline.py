"""``hockey_baseline``: the robot's plain hand-written player, through ``arm_driver``.

It watches the puck (``/vision/puck``) and its own paddle (``/hockey/paddle_state``, from the arm
driver's forward kinematics) and after every sighting of the puck publishes where the paddle should
go on ``/hockey/paddle_trajectory`` (:mod:`lfo_primitives_ros.hockey.baseline`: block on the line in
front of the goal, return slow pucks in reach). While the puck is unseen it keeps sending its last
guard position every ``resend_period_s``, so the driver's command watchdog does not stop the arm
in the middle of a game; a puck unseen for ``puck_timeout_s`` is no longer planned for (guard in
the middle of the goal). Not learning: the benchmark a learning agent has to beat.

    ros2 run lfo_primitives_ros hockey_baseline --ros-args --params-file config/hockey/cell.yaml

Malformed or wrong-frame messages are counted on ``/diagnostics`` and never planned on; so are the
plans published, by what they did (guard, block, set, strike).
"""

from __future__ import annotations

import sys
from collections import Counter

from nav_msgs.msg import Odometry
from rclpy.node import Node

from lfo_msgs_py import codecs, frames, topics
from lfo_msgs_py.config import ConfigNotFound, resolve_config_path
from lfo_msgs_py.ros.diagnostics import DiagnosticsPublisher, Health, Level
from lfo_msgs_py.ros.endpoints import publisher, subscription
from lfo_msgs_py.ros.params import Param, ParameterError, declare_parameters
from lfo_msgs_py.ros.runner import run_node
from lfo_msgs_py.values import PaddleTrajectory
from lfo_primitives_ros.hockey.baseline import BaselineParams, BaselinePlayer
from lfo_primitives_ros.hockey.puck_model import PuckBelief, PuckModel
from lfo_primitives_ros.hockey.table import TableError, load_table

_DEFAULTS = BaselineParams()

PARAMS = (
    Param(name='table', type=str, default='hockey/table.yaml',
          description="The table file (the simulator's too); a relative path is looked up in the installed config directory."),
    Param(name='defence_x', type=float, default=_DEFAULTS.defence_x, low=-2.5, high=0.0,
          description='The line in front of the goal the paddle keeps to (m, table frame).'),
    Param(name='cover', type=float, default=_DEFAULTS.cover, low=0.0, high=1.0,
          description="How far from the goal's axis the paddle goes along that line (m)."),
    Param(name='return_zone_x', type=list[float], default=list(_DEFAULTS.return_zone_x), length=2,
          description='Where (x range, m) a slow puck is within reach to be hit back.'),
    Param(name='return_zone_y', type=float, default=_DEFAULTS.return_zone_y, low=0.0, high=1.5,
          description="... and how far (m) either side of the table's axis."),
    Param(name='slow_speed', type=float, default=_DEFAULTS.slow_speed, low=0.0, high=5.0,
          description='A puck slower than this within reach is hit back (m/s).'),
    Param(name='strike_speed', type=float, default=_DEFAULTS.strike_speed, low=0.1, high=5.0,
          description="The paddle's speed through the puck when hitting it back (m/s)."),
    Param(name='travel_speed', type=float, default=_DEFAULTS.travel_speed, low=0.1, high=5.0,
          description='The speed (m/s) the plan assumes for getting somewhere, to time its points.'),
    Param(name='puck_timeout_s', type=float, default=0.5, low=0.05, high=60.0,
          description='A puck unseen this long is no longer planned for: the paddle guards the middle of the goal.'),
    Param(name='resend_period_s', type=float, default=0.05, low=0.005, high=1.0,
          description="Without sightings, the last plan is sent again this often (less than the driver's 0.1 s watchdog)."),
)


class HockeyBaselineNode(Node):
    def __init__(self) -> None:
        super().__init__('hockey_baseline')
        config = declare_parameters(self, PARAMS)
        try:
            table = load_table(resolve_config_path(config['table']))
        except (TableError, ConfigNotFound) as error:
            raise ParameterError(f"parameter 'table': {error}") from None
        zone = tuple(config['return_zone_x'])
        if not zone[0] < zone[1]:
            raise ParameterError(f"parameter 'return_zone_x': {list(zone)} is not an increasing range")
        params = BaselineParams(defence_x=config['defence_x'], cover=config['cover'], return_zone_x=(zone[0], zone[1]),
                                return_zone_y=config['return_zone_y'], slow_speed=config['slow_speed'],
                                strike_speed=config['strike_speed'], travel_speed=config['travel_speed'],
                                model=PuckModel(half_width=table.width / 2 - table.puck_radius, damping=table.puck_decay_per_s))
        try:
            self._player = BaselinePlayer(table, params)
        except ValueError as error:
            raise ParameterError(f"parameter 'defence_x': {error}") from None
        self._timeout_ns = round(config['puck_timeout_s'] * 1e9)
        self._puck: PuckBelief | None = None
        self._puck_seen_ns: int | None = None
        self._paddle: tuple[float, float] | None = None
        self._refused: Counter[str] = Counter()
        self._plans: Counter[str] = Counter()
        self._last_sent_ns: int | None = None
        self._trajectory_pub = publisher(self, topics.HOCKEY_PADDLE_TRAJECTORY)
        subscription(self, topics.vision_topic('puck'), self._on_puck)
        subscription(self, topics.HOCKEY_PADDLE_STATE, self._on_paddle)
        self._resend_ns = round(config['resend_period_s'] * 1e9)
        self.create_timer(config['resend_period_s'], self._on_timer)
        self._diagnostics = DiagnosticsPublisher(self, hardware_id='hockey_baseline', tasks={'player': self._health})
        self.get_logger().info(f"guarding x = {params.defence_x:.3f} m, returning slow pucks in x {list(zone)} m")

    def _decode(self, msg: Odometry, topic: str) -> tuple[float, float, float, float] | None:
        try:
            state = codecs.object_state_from_msg(msg)
        except codecs.EncodingError as error:
            if not self._refused[f'malformed {topic}']:
                self.get_logger().warn(f'ignoring malformed {topic} messages: {error} (logged once; counted)')
            self._refused[f'malformed {topic}'] += 1
            return None
        if state.frame_id != frames.TABLE:
            self._refused[f'wrong frame {topic}'] += 1
            return None
        return state.x, state.y, state.vx, state.vy

    def _on_puck(self, msg: Odometry) -> None:
        values = self._decode(msg, 'puck')
        if values is None:
            return
        self._puck = PuckBelief(*values)
        self._puck_seen_ns = self.get_clock().now().nanoseconds
        self._send()

    def _on_paddle(self, msg: Odometry) -> None:
        values = self._decode(msg, 'paddle')
        if values is not None:
            self._paddle = (values[0], values[1])

    def _on_timer(self) -> None:
        now = self.get_clock().now().nanoseconds
        if self._last_sent_ns is not None and now - self._last_sent_ns < self._resend_ns:
            return
        if self._puck_seen_ns is not None and now - self._puck_seen_ns > self._timeout_ns:
            self._puck = None
        self._send()

    def _send(self) -> None:
        now = self.get_clock().now().nanoseconds
        points = self._player.plan(self._puck, self._paddle)
        self._trajectory_pub.publish(codecs.paddle_trajectory_to_msg(
            PaddleTrajectory(stamp_ns=max(now, 0), frame_id=frames.TABLE, points=tuple(points))))
        self._plans[self._player.mode] += 1
        self._last_sent_ns = now

    def _health(self) -> Health:
        values: dict[str, object] = {'mode': self._player.mode, 'puck_seen': self._puck is not None,
                                     'paddle_known': self._paddle is not None,
                                     **{f'plans {mode}': n for mode, n in sorted(self._plans.items())},
                                     **{f'refused {cause}': n for cause, n in sorted(self._refused.items())}}
        if self._paddle is None:
            return Health(level=Level.WARN, message='no paddle state from arm_driver yet', values=values)
        if self._puck is None:
            return Health(level=Level.WARN, message='puck not seen: guarding the goal', values=values)
        return Health(level=Level.OK, message=f'playing ({self._player.mode})', values=values)


def main() -> None:
    sys.exit(run_node(HockeyBaselineNode, name='hockey_baseline'))
