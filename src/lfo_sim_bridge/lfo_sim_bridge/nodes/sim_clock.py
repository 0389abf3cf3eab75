"""``sim_clock``: publishes simulated time on ``/clock`` at a chosen real-time factor.

The time source of a simulated cell for nodes started with ``use_sim_time:=true``. Its own timers
run on the steady clock, so it keeps time whatever its ``use_sim_time`` says.

    ros2 run lfo_sim_bridge sim_clock --ros-args -p rate_hz:=60.0 -p real_time_factor:=2.0
"""

from __future__ import annotations

import math
import sys
import time

from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rosgraph_msgs.msg import Clock as ClockMsg

from lfo_msgs_py.codecs import stamp_to_msg
from lfo_msgs_py.ros.diagnostics import DiagnosticsPublisher, Health, Level
from lfo_msgs_py.ros.endpoints import publisher
from lfo_msgs_py.ros.params import Param, declare_parameters
from lfo_msgs_py.ros.runner import run_node
from lfo_msgs_py.topics import CLOCK
from lfo_sim_bridge.pacing import FramePacer

_MIN_TICK_S = 0.001

PARAMS = (
    Param(name='rate_hz', type=float, default=60.0, low=1.0, high=1000.0,
          description='Simulated frames per simulated second; /clock advances one frame at a time.'),
    Param(name='real_time_factor', type=float, default=1.0, low=0.01, high=100.0,
          description='Simulated seconds per wall second.'),
    Param(name='progress_period_s', type=float, default=5.0, low=0.0, high=3600.0,
          description='Wall seconds between progress log lines; 0 logs none.'),
)


class SimClockNode(Node):
    def __init__(self) -> None:
        super().__init__('sim_clock')
        config = declare_parameters(self, PARAMS)
        frame_wall_s = 1.0 / config['rate_hz'] / config['real_time_factor']
        # Wake at most every millisecond: /clock may step several frames per tick, but a fast
        # clock must not spin a core.
        tick_s = max(frame_wall_s, _MIN_TICK_S)
        self._pacer = FramePacer(
            frame_period_ns=round(1e9 / config['rate_hz']),
            real_time_factor=config['real_time_factor'],
            start_wall_s=time.monotonic(),
            max_lag_frames=math.ceil(tick_s / frame_wall_s) + 10,
        )
        self._target_factor = config['real_time_factor']
        self._publisher = publisher(self, CLOCK)
        steady = Clock(clock_type=ClockType.STEADY_TIME)
        self.create_timer(tick_s, self._tick, clock=steady)
        if config['progress_period_s'] > 0:
            self.create_timer(config['progress_period_s'], self._log_progress, clock=steady)
        self._diagnostics = DiagnosticsPublisher(self, hardware_id='simulation', tasks={'clock': self._health})
        self._publisher.publish(ClockMsg(clock=stamp_to_msg(0)))
        self.get_logger().info(
            f"publishing {CLOCK.name} at {config['rate_hz']:g} Hz simulated, "
            f'real-time factor {self._target_factor:g}'
        )

    def _tick(self) -> None:
        if self._pacer.advance(time.monotonic()):
            self._publisher.publish(ClockMsg(clock=stamp_to_msg(self._pacer.sim_time_ns)))

    def _log_progress(self) -> None:
        factor = self._pacer.achieved_factor(time.monotonic())
        self.get_logger().info(f'sim time {self._pacer.sim_time_ns / 1e9:.1f} s, real-time factor {factor:.2f}')

    def _health(self) -> Health:
        factor = self._pacer.achieved_factor(time.monotonic())
        behind = self._pacer.frames_given_up > 0 or factor < 0.9 * self._target_factor
        return Health(
            level=Level.WARN if behind else Level.OK,
            message='behind the requested real-time factor' if behind else 'keeping time',
            values={
                'sim_time_s': f'{self._pacer.sim_time_ns / 1e9:.3f}',
                'real_time_factor': f'{factor:.3f}',
                'frames_given_up': self._pacer.frames_given_up,
            },
        )


def main() -> None:
    sys.exit(run_node(SimClockNode, name='sim_clock'))
