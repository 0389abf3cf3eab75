"""Ten minutes of air hockey, the scripted person against the baseline, through the live simulated graph.

    source scripts/env.sh && python scripts/hockey_play.py --minutes 10 [--seed 0] [--domain 42]

The cell ``hockey_sim`` runs as separate processes (hockey_sim, arm_driver, blob_tracker, hockey_baseline)
in synchronous time, so the game is the seed's and as fast as the graph answers, for ``--minutes`` of
simulated play; its progress lines are printed as they come. At the end a table: the score (the
simulator's rules, from ground truth: one game over the whole run; and the referee's games, judged from
the camera on /hockey/game_events, with their goals), the person's shots by kind (their intent labels
on /sim/demonstrator/intent, and the strikes the simulator saw them take), the robot's blocks and returns
(its paddle's touches of the puck, from the simulator's ground truth), and what the tracker saw: its puck
estimates on /vision/puck against /sim/puck of the same frame, RMS per half of the table, and the frames
with the puck in play it gave no estimate for.
"""

from __future__ import annotations

import argparse
import math
import os
import signal
import subprocess
import sys
import tempfile
import time
from collections import Counter
from pathlib import Path

import rclpy
import yaml
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor

from lfo_msgs_py import codecs, topics
from lfo_msgs_py.ros.qos import qos_profile
from lfo_msgs_py.values import GameEvent, GameEventKind, IntentLabel

ROOT = Path(__file__).resolve().parents[1]


def cell_file(directory: Path, *, minutes: float, seed: int, port: int) -> Path:
    """The shipped cell, in synchronous time for ``minutes`` of play, its joint controller on ``port``."""
    cell = yaml.safe_load((ROOT / 'config' / 'cells' / 'hockey_sim.yaml').read_text())
    address = f'udp://127.0.0.1:{port}'
    overrides = {
        'hockey_sim': {'time_mode': 'synchronous', 'seed': seed, 'duration_s': minutes * 60.0,
                       'controller_address': address, 'progress_period_s': 20.0},
        # The simulator waits for the driver's every answer; a busy machine pausing it is not a lost link.
        'arm_driver': {'address': address, 'link_timeout_s': 10.0},
    }
    for node in cell['nodes']:
        node['parameters'] = {**node.get('parameters', {}), **overrides.get(node['name'], {})}
    path = directory / 'hockey_sim.yaml'
    path.write_text(yaml.safe_dump(cell))
    return path


class Watcher:
    """What the game's topics said: events, intents, the tracker's puck and the truth, hockey_sim's figures."""

    def __init__(self, node: rclpy.node.Node) -> None:
        self.events: list[GameEvent] = []
        """The simulator's judgement of play, from ground truth."""
        self.judged: list[GameEvent] = []
        """The referee's, from the camera."""
        self.intents: list[IntentLabel] = []
        self.truth: dict[int, tuple[float, float]] = {}
        self.seen: dict[int, tuple[float, float]] = {}
        self.figures: dict[str, str] = {}
        for spec, handle in ((topics.SIM_HOCKEY_GAME_EVENTS, self._event), (topics.HOCKEY_GAME_EVENTS, self._judged),
                             (topics.SIM_INTENT, self._intent),
                             (topics.sim_object_topic('puck'), self._truth), (topics.vision_topic('puck'), self._seen),
                             (topics.DIAGNOSTICS, self._diagnostics)):
            node.create_subscription(spec.msg_class(), spec.name, handle, qos_profile(spec))

    def _event(self, msg) -> None:
        self.events.append(codecs.envelope_from_msg(msg, GameEvent))

    def _judged(self, msg) -> None:
        self.judged.append(codecs.envelope_from_msg(msg, GameEvent))

    def _intent(self, msg) -> None:
        self.intents.append(codecs.envelope_from_msg(msg, IntentLabel))

    def _truth(self, msg) -> None:
        state = codecs.object_state_from_msg(msg)
        self.truth[state.stamp_ns] = (state.x, state.y)

    def _seen(self, msg) -> None:
        state = codecs.object_state_from_msg(msg)
        self.seen[state.stamp_ns] = (state.x, state.y)

    def _diagnostics(self, msg) -> None:
        for status in msg.status:
            if status.name.startswith('hockey_sim'):
                self.figures = {kv.key: kv.value for kv in status.values}

    def report(self) -> str:
        goals = [e for e in self.events if e.kind is GameEventKind.GOAL]
        served = sum(e.kind is GameEventKind.SERVED for e in self.events)
        score = goals[-1].detail.split(': ', 1)[1].split(';')[0] if goals else 'robot 0 - person 0'
        intents = Counter(i.kind for i in self.intents)
        f = self.figures
        lines = [f'score                  {score}  ({len(goals)} goals, {served} serves, '
                 f"{sum(e.kind is GameEventKind.STUCK for e in self.events)} re-served after 15 s on one half)",
                 f"referee (camera)       {sum(e.kind is GameEventKind.STARTED for e in self.judged)} games, "
                 f"{sum(e.kind is GameEventKind.GOAL for e in self.judged)} goals, "
                 f"{sum(e.kind is GameEventKind.SERVED for e in self.judged)} serves",
                 f"person's shots         intended: {intents['straight_shot']} straight, {intents['bank_shot']} bank, "
                 f"{intents['slow_puck']} slow-puck pushes, {intents['defend_goal']} defences; "
                 f"struck: {f.get('shots_straight', '?')} straight, {f.get('shots_bank', '?')} bank",
                 f"robot                  {f.get('robot_blocks', '?')} blocks, {f.get('robot_returns', '?')} returns "
                 '(paddle touches of the puck, ground truth)',
                 '', 'tracker (puck)   frames  estimated  lost   RMS (mm)']
        for half, inside in (('robot half', lambda x: x < 0), ('far half', lambda x: x >= 0)):
            frames = [stamp for stamp, (x, _) in self.truth.items() if inside(x)]
            errors = [math.dist(self.truth[s], self.seen[s]) for s in frames if s in self.seen]
            rms = math.sqrt(sum(e * e for e in errors) / len(errors)) * 1e3 if errors else math.nan
            lines.append(f'{half:<15} {len(frames):7d}  {len(errors):9d}  {len(frames) - len(errors):4d}  {rms:9.2f}')
        lines.append(f"camera frames {f.get('camera_frames', '?')}, frames the tracker did not answer "
                     f"{f.get('frames_unanswered', '?')}, simulated {f.get('sim_time_s', '?')} s")
        return '\n'.join(lines)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--minutes', type=float, default=10.0, help='simulated minutes of play')
    parser.add_argument('--seed', type=int, default=0)
    parser.add_argument('--domain', type=int, default=int(os.environ.get('ROS_DOMAIN_ID', '42')),
                        help='ROS_DOMAIN_ID of the run (discovery stays on this machine)')
    parser.add_argument('--port', type=int, default=7650, help="the emulated joint controller's UDP port")
    args = parser.parse_args()
    os.environ.update(ROS_DOMAIN_ID=str(args.domain), ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST')
    rclpy.init(domain_id=args.domain)
    node = rclpy.create_node('hockey_play')
    watcher = Watcher(node)
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    started = time.monotonic()
    with tempfile.TemporaryDirectory() as tmp:
        cell = subprocess.Popen(['cell', str(cell_file(Path(tmp), minutes=args.minutes, seed=args.seed, port=args.port))])
        try:
            while cell.poll() is None:
                executor.spin_once(timeout_sec=0.05)
        except (KeyboardInterrupt, ExternalShutdownException):  # Ctrl-C: stop the cell, report what was played
            cell.send_signal(signal.SIGINT)
            cell.wait()
        else:
            for _ in range(20):  # what is still on its way
                executor.spin_once(timeout_sec=0.05)
    print(f'\n{args.minutes:g} simulated minutes, seed {args.seed}, in {time.monotonic() - started:.0f} s of wall time\n')
    print(watcher.report())
    node.destroy_node()
    rclpy.try_shutdown()
    sys.exit(0 if watcher.figures else 1)


if __name__ == '__main__':
    main()
