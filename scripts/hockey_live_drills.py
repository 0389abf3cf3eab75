"""The harness's shot drills through the live node graph, beside the same drills taken in one process.

    source scripts/env.sh && python scripts/hockey_live_drills.py --database var/hockey/observed.db --drills 8 \\
        [--seed 0] [--models learned] [--plants kinematic arm] [--domain 170]

The drills are ``drills(--drills, seed=--seed)`` of ``lfo_sim_bridge.hockey.drills`` (a straight and a bank shot
each at a puck at rest). First ``shot_drill`` takes each of them in one process with the agent's shot
controllers (``config/hockey/agent.yaml``, environment models ``--models`` from ``--database``) on every plant of
``--plants``. Then the real executables take them: hockey_sim in synchronous time with its drill scene
(``drills:=true``: nobody serves, the person's mallet aside, the puck put down on ``/sim/hockey/put_puck``),
arm_driver, blob_tracker and primitive_controllers (``task: hockey``, the same models from the same database).
For each drill this script, as the operator at the table, brings the paddle back to where it rests at start-up,
puts the puck down at the drill's place, and 0.6 s later (as ``shot_drill`` begins) hands the controllers the
drill's decision on ``/primitives/active`` (its kind and sub-goal, as the selector publishes one; no time limit,
as ``shot_drill`` has none, unless ``--time-limit-s``). The controller plays from what the cell sees (the tracker's
puck, the arm's paddle state); where the puck crossed the person's goal line is ground truth (the GOAL event's y on
``/sim/hockey/game_events``, or where it met the end rim beside the goal, from ``/sim/puck``: the tally's
measure). Between drills, while no controller commands, the script holds the paddle itself (a synchronous
simulator waits for a plan after every frame that shows the puck).

It prints a row per drill as it ends (the live crossing and error beside the in-process error of each plant,
and how each ended), then per kind the shots that crossed and the mean absolute error of each. The physics'
noise draws differ between the two (one simulator seed for the whole live run, one per drill in process), so
single shots differ by the table's noise (an impact's direction jitters by 0.02 rad: about 3 cm at the goal);
the means are what compares. A drill takes about 15-25 s of wall time in the graph on two cores.
Exit code 2 when the database or a file cannot be used, 1 when the graph did not complete the drills.
"""

from __future__ import annotations

import argparse
import csv
import math
import os
import signal
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import rclpy
import yaml
from geometry_msgs.msg import PointStamped
from rclpy.executors import SingleThreadedExecutor

from lfo_msgs_py import codecs, frames, topics
from lfo_msgs_py.config import resolve_config_path
from lfo_msgs_py.paramfile import node_parameters
from lfo_msgs_py.ros.qos import qos_profile
from lfo_msgs_py.values import ActivePrimitive, GameEvent, GameEventKind, PaddlePoint, PaddleTrajectory, PrimitiveOutcome
from lfo_primitives_ros.framework.database import DatabaseError, PrimitiveDatabase
from lfo_primitives_ros.hockey.controllers import controller_maker
from lfo_primitives_ros.hockey.models import EnvironmentModels, ExactModels, LearnedModels
from lfo_primitives_ros.hockey.table import Table, TableError, load_table
from lfo_primitives_ros.hockey.task import SHOT_KINDS
from lfo_sim_bridge.hockey.drills import Drill, drills, shot_drill
from lfo_sim_bridge.hockey.experiment import driver_reach
from lfo_sim_bridge.hockey.in_process import PLANTS
from lfo_sim_bridge.hockey.tally import EndCrossing, RobotShot

ROOT = Path(__file__).resolve().parents[1]
BEGIN_AFTER_S = 0.6
"""Simulated time from the puck put down to the decision: ``shot_drill`` steps its controller from 0.6 s on."""
TIMEOUT_S = 6.0
"""Simulated time from the puck put down after which a drill that has not crossed is short, as ``shot_drill``'s
(``--timeout-s``: a slower shot still crosses)."""
REST_TOLERANCE_M = 0.003
TRAVEL_SPEED = 0.5
"""How fast the operator brings the paddle back to rest (m/s; the driver shapes it further)."""
_NODES = ('hockey_sim', 'arm_driver', 'blob_tracker', 'primitive_controllers')


@dataclass(frozen=True, kw_only=True)
class LiveShot:
    drill: Drill
    crossed_y: float | None
    outcome: str
    """``goal``, ``wide`` (the end rim beside the goal), ``short`` (no crossing in time)."""
    detail: str
    """What the controller reported."""

    @property
    def error_m(self) -> float | None:
        return None if self.crossed_y is None else self.crossed_y - self.drill.sub_goal['target_y']


def cell_file(directory: Path, *, seed: int, port: int, database: Path | None, models: str, plan_wait_s: float,
              truth_puck: bool = False, paddle_rate_hz: float | None = None, latency_s: float | None = None) -> Path:
    """The agent cell's simulator, driver, tracker and controllers (no selector, referee or person), for drills.

    ``truth_puck``: the controllers see the simulator's true puck instead of the tracker's (what the camera and
    vision add to the errors); ``paddle_rate_hz``: the arm's paddle state at another rate than the driver's 100 Hz;
    ``latency_s``: hockey_sim's ``sync_latency_s``, by when a frame's plan must have come (0: at the frame, as in process).
    """
    cell = yaml.safe_load((ROOT / 'config' / 'cells' / 'hockey_agent.yaml').read_text())
    address = f'udp://127.0.0.1:{port}'
    overrides = {
        'hockey_sim': {'seed': seed, 'drills': True, 'controller_address': address, 'sync_plan_wait_s': plan_wait_s,
                       'progress_period_s': 60.0, **({'sync_latency_s': latency_s} if latency_s is not None else {})},
        'arm_driver': {'address': address, **({'state_rate_hz': paddle_rate_hz} if paddle_rate_hz else {})},
        'primitive_controllers': {'models': models, **({'database': str(database.resolve())} if database else {})},
    }
    cell['nodes'] = [node for node in cell['nodes'] if node['name'] in _NODES]
    for node in cell['nodes']:
        node['parameters'] = {**node.get('parameters', {}), **overrides.get(node['name'], {})}
        if truth_puck and node['name'] == 'primitive_controllers':
            node['remappings'] = {topics.vision_topic('puck').name: topics.sim_object_topic('puck').name}
    cell['cell'] = 'hockey_live_drills'
    path = directory / 'hockey_live_drills.yaml'
    path.write_text(yaml.safe_dump(cell))
    return path


class Operator:
    """The person at the table running the drills: puts the puck down, hands over the decision, watches the truth."""

    def __init__(self, node: rclpy.node.Node, table: Table, time_limit_s: float) -> None:
        self.node = node
        self.table = table
        self.time_limit_s = time_limit_s
        self.clock_ns = -1
        self.paddle: tuple[float, float, float] | None = None
        """The arm's paddle (x, y, speed) from /hockey/paddle_state."""
        self.rest: tuple[float, float] | None = None
        """Where the paddle was at start-up (the arm's rest posture): every drill starts from there, as in process."""
        self.events: list[GameEvent] = []
        self.outcomes: list[PrimitiveOutcome] = []
        self.truth: list[tuple[int, float, float, float, float]] = []
        self.seen_ns = -1
        """The newest tracker sighting of the puck."""
        self.holding = True
        """Whether the operator commands the paddle (no controller does)."""
        self.sequence = 0
        self._put = node.create_publisher(PointStamped, topics.SIM_HOCKEY_PUT_PUCK.name, qos_profile(topics.SIM_HOCKEY_PUT_PUCK))
        self._active = node.create_publisher(topics.PRIMITIVE_ACTIVE.msg_class(), topics.PRIMITIVE_ACTIVE.name,
                                             qos_profile(topics.PRIMITIVE_ACTIVE))
        self._plan = node.create_publisher(topics.HOCKEY_PADDLE_TRAJECTORY.msg_class(), topics.HOCKEY_PADDLE_TRAJECTORY.name,
                                           qos_profile(topics.HOCKEY_PADDLE_TRAJECTORY))
        for spec, handle in ((topics.CLOCK, self._clock), (topics.HOCKEY_PADDLE_STATE, self._paddle),
                             (topics.SIM_HOCKEY_GAME_EVENTS, self._event), (topics.PRIMITIVE_STATUS, self._status),
                             (topics.sim_object_topic('puck'), self._truth), (topics.vision_topic('puck'), self._seen)):
            node.create_subscription(spec.msg_class(), spec.name, handle, qos_profile(spec))
        self._target: tuple[float, float] | None = None

    # -- what the graph says -------------------------------------------------------------------------------
    def _clock(self, msg) -> None:
        self.clock_ns = codecs.stamp_from_msg(msg.clock)
        if self.holding:
            self._hold()

    def _paddle(self, msg) -> None:
        state = codecs.object_state_from_msg(msg)
        self.paddle = (state.x, state.y, math.hypot(state.vx, state.vy))
        if self.rest is None:
            self.rest = (state.x, state.y)

    def _event(self, msg) -> None:
        self.events.append(codecs.envelope_from_msg(msg, GameEvent))

    def _status(self, msg) -> None:
        outcome = codecs.envelope_from_msg(msg, PrimitiveOutcome)
        self.outcomes.append(outcome)
        if outcome.sequence == self.sequence:  # the drill's controller is done: the operator holds the paddle
            self.holding = True

    def _truth(self, msg) -> None:
        s = codecs.object_state_from_msg(msg)
        self.truth.append((s.stamp_ns, s.x, s.y, s.vx, s.vy))

    def _seen(self, msg) -> None:
        self.seen_ns = max(self.seen_ns, codecs.stamp_from_msg(msg.header.stamp))

    # -- what the operator does ----------------------------------------------------------------------------
    def _hold(self) -> None:
        """The paddle to the operator's target (or where it is), commanded at every frame no controller commands."""
        if self.paddle is None or self.clock_ns < 0:
            return
        x, y = self._target or self.paddle[:2]
        due_s = max(math.dist((x, y), self.paddle[:2]) / TRAVEL_SPEED, 0.02)
        trajectory = PaddleTrajectory(stamp_ns=self.clock_ns, frame_id=frames.TABLE,
                                      points=(PaddlePoint(time_s=due_s, x=x, y=y),))
        self._plan.publish(codecs.paddle_trajectory_to_msg(trajectory))

    def at_rest(self) -> bool:
        assert self.rest is not None and self.paddle is not None
        return math.dist(self.rest, self.paddle[:2]) <= REST_TOLERANCE_M and self.paddle[2] < 0.01

    def bring_back(self) -> None:
        self._target = self.rest

    def put(self, x: float, y: float) -> None:
        msg = PointStamped()
        msg.header.frame_id = frames.TABLE
        msg.header.stamp = codecs.stamp_to_msg(max(self.clock_ns, 0))
        msg.point.x, msg.point.y = x, y
        self._put.publish(msg)

    def decide(self, drill: Drill) -> int:
        """The drill's decision, as the selector would publish it; the operator lets go of the paddle."""
        self.sequence += 1
        self.holding, self._target = False, None
        self._active.publish(codecs.envelope_to_msg(ActivePrimitive(
            stamp_ns=self.clock_ns, sequence=self.sequence, kind=drill.kind, sub_goal=dict(drill.sub_goal),
            time_limit_s=self.time_limit_s)))
        return self.sequence

    def end(self) -> None:
        """Nothing runs (an empty decision), and the operator holds the paddle again."""
        self.sequence += 1
        self._active.publish(codecs.envelope_to_msg(ActivePrimitive(stamp_ns=self.clock_ns, sequence=self.sequence, kind='')))
        self.holding = True

    def controllers(self) -> int:
        return self._active.get_subscription_count()


class Graph:
    """Spins the operator's node until a condition holds, failing when the cell has exited or time ran out."""

    def __init__(self, executor: SingleThreadedExecutor, cell: subprocess.Popen[bytes]) -> None:
        self.executor = executor
        self.cell = cell

    def until(self, done, what: str, timeout_s: float) -> None:
        deadline = time.monotonic() + timeout_s
        while not done():
            if self.cell.poll() is not None:
                raise RuntimeError(f'the cell exited (code {self.cell.returncode}) while waiting for {what}')
            if time.monotonic() > deadline:
                raise RuntimeError(f'no {what} within {timeout_s:g} s of wall time')
            self.executor.spin_once(timeout_sec=0.05)


def live_drill(graph: Graph, op: Operator, drill: Drill, *, wall_timeout_s: float, timeout_s: float = TIMEOUT_S) -> LiveShot:
    """One drill through the graph: paddle to rest, puck down, the decision, then the truth followed to the end."""
    op.bring_back()
    graph.until(op.at_rest, 'paddle back at rest', wall_timeout_s)
    events_before = len(op.events)
    op.put(*drill.puck)

    def served() -> GameEvent | None:
        return next((e for e in op.events[events_before:] if e.kind is GameEventKind.SERVED
                     and math.dist((e.x, e.y), drill.puck) < 1e-9), None)

    graph.until(lambda: served() is not None, 'the puck put down (a SERVED event)', wall_timeout_s)
    put = served()
    assert put is not None
    put_ns = put.stamp_ns
    begin_ns = put_ns + round((BEGIN_AFTER_S - 1.0 / 60.0) * 1e9)  # its next frame is the controller's first step
    graph.until(lambda: op.clock_ns >= begin_ns and op.seen_ns >= put_ns, 'the tracker seeing the puck put down',
                wall_timeout_s)
    truth_from = len(op.truth)
    sequence = op.decide(drill)
    crossing = EndCrossing(op.table)
    result: dict[str, object] = {}

    def ended() -> bool:
        nonlocal truth_from
        for e in op.events[events_before:]:
            if e.stamp_ns > put_ns and e.kind is GameEventKind.GOAL and e.x > 0:
                result.update(y=e.y, outcome='goal')
                return True
            if e.stamp_ns > put_ns and e.kind in (GameEventKind.GOAL, GameEventKind.OFF_TABLE, GameEventKind.STUCK):
                result.update(y=None, outcome='short')
                return True
        for stamp, x, y, vx, vy in op.truth[truth_from:]:
            truth_from += 1
            if stamp <= put_ns:
                continue
            wide = crossing.update(x, y, vx, vy)
            if wide is not None:
                result.update(y=wide, outcome='wide')
                return True
        if op.clock_ns > put_ns + round(timeout_s * 1e9):
            result.update(y=None, outcome='short')
            return True
        return False

    graph.until(ended, 'the end of the drill', wall_timeout_s * 4)
    if not any(o.sequence == sequence for o in op.outcomes):  # still running: its end is the operator's
        graph.until(lambda: any(o.sequence == sequence for o in op.outcomes) or op.clock_ns > put_ns + round(timeout_s * 1e9),
                    'the controller\'s report', wall_timeout_s)
    report = next((o for o in op.outcomes if o.sequence == sequence), None)
    op.end()
    detail = f'{report.result.value}: {report.detail}' if report is not None else 'no report'
    if result['outcome'] == 'short' and op.truth and op.truth[-1][0] > put_ns:  # where it was left: stopped, back, slow
        _, x, y, vx, vy = op.truth[-1]
        detail += f'; the puck at ({x:.2f}, {y:.2f}) m, ({vx:.2f}, {vy:.2f}) m/s at the end'
    return LiveShot(drill=drill, crossed_y=result['y'], outcome=str(result['outcome']), detail=detail)  # type: ignore[arg-type]


def _models(kind: str, database: Path | None, table: Table) -> EnvironmentModels:
    if kind == 'exact':
        return ExactModels(table)
    if database is None:
        raise ValueError('learned models need --database')
    with PrimitiveDatabase(database, task='hockey') as db:
        return LearnedModels.from_database(db)


def _error(value: float | None) -> str:
    return f'{value * 100:+7.1f}' if value is not None else '      -'


def _mean_abs(errors: Sequence[float | None]) -> tuple[int, float]:
    known = [abs(e) for e in errors if e is not None]
    return len(known), statistics.fmean(known) if known else math.nan


def write_csv(path: Path, live: Sequence[LiveShot], harness: dict[str, list[RobotShot | None]]) -> None:
    """One row per drill taken live (m): its target, the live crossing and outcome, each plant's in process."""
    with open(path, 'w', newline='') as file:
        writer = csv.writer(file)
        writer.writerow(['drill', 'kind', 'seed', 'target_y', 'live_crossed_y', 'live_error', 'live_outcome', 'live_report',
                         *(f'{plant}_{field}' for plant in harness for field in ('crossed_y', 'error', 'outcome'))])
        for i, shot in enumerate(live):
            row: list[object] = [i + 1, shot.drill.kind, shot.drill.seed, shot.drill.sub_goal['target_y'], shot.crossed_y,
                                 shot.error_m, shot.outcome, shot.detail]
            for shots in harness.values():
                theirs = shots[i]
                row += [theirs.crossed_y, theirs.error_m, theirs.outcome] if theirs else [None, None, 'none']
            writer.writerow(['' if value is None else value for value in row])


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--database', type=Path, help="the primitive database the learned models' samples come from")
    parser.add_argument('--drills', type=int, default=6, help='drills of each kind')
    parser.add_argument('--seed', type=int, default=0, help="the drills' seed (and the live simulator's)")
    parser.add_argument('--kinds', nargs='+', choices=SHOT_KINDS, default=list(SHOT_KINDS))
    parser.add_argument('--models', choices=('learned', 'exact'), default='learned')
    parser.add_argument('--plants', nargs='+', choices=tuple(PLANTS), default=['kinematic'],
                        help='the in-process plants to take the drills on too (kinematic: the harness\'s)')
    parser.add_argument('--domain', type=int, default=int(os.environ.get('ROS_DOMAIN_ID', '170')),
                        help='ROS_DOMAIN_ID of the live run (discovery stays on this machine)')
    parser.add_argument('--port', type=int, default=7660, help="the emulated joint controller's UDP port")
    parser.add_argument('--time-limit-s', type=float, default=0.0,
                        help="the decisions' time limit (s); 0: none, as in shot_drill (the selector gives shots 2 s: "
                             "--time-limit-s 2, after which the controller's gate ends a shot not yet struck)")
    parser.add_argument('--truth-puck', action='store_true',
                        help="the controllers see the true puck (/sim/puck) instead of the tracker's: what vision adds")
    parser.add_argument('--paddle-rate-hz', type=float,
                        help="arm_driver's state_rate_hz: how often the controllers learn where the paddle is (default 100)")
    parser.add_argument('--latency-s', type=float,
                        help="hockey_sim's sync_latency_s: simulated time from a frame by which its plan acts (default 0.008)")
    parser.add_argument('--timeout-s', type=float, default=TIMEOUT_S,
                        help='simulated seconds from the puck put down in which a live shot must cross (shot_drill: 6)')
    parser.add_argument('--plan-wait-s', type=float, default=1.0,
                        help="wall seconds the synchronous simulator waits for a controller's plan after a frame")
    parser.add_argument('--csv', type=Path, help='every drill to this file: the live and in-process crossings and outcomes')
    parser.add_argument('--details', action='store_true', help="each live row ends with the controller's report")
    parser.add_argument('--log', type=Path, help="the cell's output (default: a temporary file, shown on failure)")
    parser.add_argument('--wall-timeout-s', type=float, default=300.0, help='wall seconds any one wait may take')
    args = parser.parse_args(argv)
    if args.drills < 1:
        parser.error('--drills must be at least 1')
    out = sys.stdout
    try:
        table = load_table(resolve_config_path('hockey/table.yaml'))
        urdf = resolve_config_path('hockey/humanoid.urdf')
        agent = yaml.safe_load(resolve_config_path('hockey/agent.yaml').read_text())
        maker = controller_maker(table, _models(args.models, args.database, table), driver_reach(urdf))
        controllers = {kind: maker(kind, node_parameters(agent, '**')) for kind in args.kinds}
    except (TableError, DatabaseError, OSError, ValueError) as error:
        print(f'hockey_live_drills: {error}', file=sys.stderr)
        return 2
    planned = drills(args.drills, seed=args.seed, kinds=args.kinds)
    started = time.monotonic()
    harness: dict[str, list[RobotShot | None]] = {
        plant: [shot_drill(drill, controllers[drill.kind], table=table, urdf=urdf, plant=plant) for drill in planned]
        for plant in args.plants}
    print(f'{len(planned)} drills (seed {args.seed}, {args.models} models) taken in process on '
          f"{', '.join(args.plants)} in {time.monotonic() - started:.0f} s; now through the live graph", file=out, flush=True)

    os.environ.update(ROS_DOMAIN_ID=str(args.domain), ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST')
    rclpy.init(domain_id=args.domain)
    node = rclpy.create_node('hockey_live_drills')
    op = Operator(node, table, args.time_limit_s)
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    live: list[LiveShot] = []
    with tempfile.TemporaryDirectory() as tmp:
        log_path = args.log or Path(tmp) / 'cell.log'
        path = cell_file(Path(tmp), seed=args.seed, port=args.port, database=args.database, models=args.models,
                         plan_wait_s=args.plan_wait_s, truth_puck=args.truth_puck, paddle_rate_hz=args.paddle_rate_hz,
                         latency_s=args.latency_s)
        with open(log_path, 'wb') as log:
            cell = subprocess.Popen(['cell', str(path)], stdout=log, stderr=subprocess.STDOUT)
        graph = Graph(executor, cell)
        header = f"{'drill':>5} {'kind':>13} {'target':>7} {'live: crossed':>13} {'error':>7} {'outcome':>8}" + ''.join(
            f" {plant + ': error':>17} {'outcome':>8}" for plant in args.plants) + '   (cm)'
        try:
            graph.until(lambda: op.rest is not None and op.controllers() >= 5 and op.clock_ns >= 0,
                        'graph up (the arm\'s paddle state, five controllers)', args.wall_timeout_s)
            print(header, file=out, flush=True)
            for i, drill in enumerate(planned):
                shot = live_drill(graph, op, drill, wall_timeout_s=args.wall_timeout_s, timeout_s=args.timeout_s)
                live.append(shot)
                crossed = f'{shot.crossed_y * 100:+13.1f}' if shot.crossed_y is not None else f"{'-':>13}"
                row = f"{i + 1:>5} {drill.kind:>13} {drill.sub_goal['target_y'] * 100:+7.1f} {crossed} " \
                      f'{_error(shot.error_m)} {shot.outcome:>8}'
                for plant in args.plants:
                    theirs = harness[plant][i]
                    row += f' {_error(theirs.error_m):>17} {theirs.outcome:>8}' if theirs else f" {'-':>17} {'none':>8}"
                row += f'   {shot.detail}' if args.details else ''
                print(row, file=out, flush=True)
        except (RuntimeError, KeyboardInterrupt) as error:
            print(f'hockey_live_drills: {error}; the cell\'s output is in {log_path}' if args.log else
                  f"hockey_live_drills: {error}; the cell's last output:\n{log_path.read_text(errors='replace')[-3000:]}",
                  file=sys.stderr)
        finally:
            if cell.poll() is None:
                cell.send_signal(signal.SIGINT)
                cell.wait(60)
    print(file=out)
    print(f"{'kind':>13} {'drills':>6}  {'live: crossed':>13} {'mean |error|':>12}" + ''.join(
        f"  {plant + ': crossed':>18} {'mean |error|':>12}" for plant in args.plants) + '   (cm)', file=out)
    for kind in args.kinds:
        index = [i for i, d in enumerate(planned) if d.kind == kind and i < len(live)]
        crossed, mean = _mean_abs([live[i].error_m for i in index])
        row = f'{kind:>13} {len(index):>6}  {crossed:>13} {mean * 100:>12.1f}'
        for plant in args.plants:
            crossed, mean = _mean_abs([shot.error_m for shot in (harness[plant][i] for i in index) if shot])
            row += f'  {crossed:>18} {mean * 100:>12.1f}'
        print(row, file=out)
    if args.csv:
        write_csv(args.csv, live, harness)
    print(f'{len(live)} of {len(planned)} drills through the graph in {time.monotonic() - started:.0f} s of wall time',
          file=out, flush=True)
    node.destroy_node()
    rclpy.try_shutdown()
    return 0 if len(live) == len(planned) else 1


if __name__ == '__main__':
    sys.exit(main())
