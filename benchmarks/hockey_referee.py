"""The hockey referee judging from the head camera, against the simulator's ground truth.

    source scripts/env.sh && python benchmarks/hockey_referee.py [--seconds 60] [--seeds 1 2]

Seeded play of the scripted person against the robot's still arm (nobody drives it: the person scores,
and the puck the robot should serve rests on its half until it is re-served after 15 s) in the simulated
cell, every camera frame rendered by the head camera and tracked by the real vision core (configured from
``config/hockey/vision.yaml`` as ``blob_tracker`` is); the referee core judges the tracker's puck with the
frames as its clock, as the ``referee`` node does. Each of the simulator's goals, serves and re-serves
(``/sim/hockey/game_events`` in a live cell) is matched to the referee's nearest of its kind within
``--tolerance``; a referee event left over is an extra. Prints a row per kind: truth, referee, matched,
the largest time difference, extras, and for goals how many have the right scorer.
"""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Sequence

from lfo_msgs_py.config import resolve_config_path
from lfo_msgs_py.values import GameEvent, GameEventKind
from lfo_primitives_ros.hockey.referee import HockeyReferee, RefereeParams, scorer_of
from lfo_sim_bridge.device_link import MemoryPeer
from lfo_sim_bridge.hockey.cell import SimulatedHockeyCell
from lfo_sim_bridge.hockey.vision_check import load_cell

KINDS = (GameEventKind.GOAL, GameEventKind.SERVED, GameEventKind.STUCK, GameEventKind.OFF_TABLE)


def judge(seed: int, seconds: float) -> tuple[list[GameEvent], list[GameEvent], int]:
    """The simulator's events, the referee's from the camera, and the frames the puck was in play but not seen."""
    vision = load_cell(resolve_config_path('hockey'))
    peer = MemoryPeer()
    cell = SimulatedHockeyCell(vision.table, str(vision.urdf), peer, camera=vision.head_camera(seed=seed + 2), seed=seed)
    tracker = vision.blob_tracker()
    referee = HockeyReferee(vision.table, RefereeParams(game_s=10 * seconds))
    truth: list[GameEvent] = []
    judged: list[GameEvent] = []
    unseen = 0
    while cell.time_s < seconds:
        events, snapshot = cell.step()
        peer.to_driver.clear()
        truth += events
        if snapshot is None:
            continue
        stamp = round(snapshot.time_s * 1e9)
        judged += referee.on_time(stamp)
        puck = next((s for s in tracker.process(cell.render(snapshot), stamp).states if s.object_name == 'puck'), None)
        if puck is not None:
            judged += referee.on_sighting(puck)
        elif snapshot.puck is not None:
            unseen += 1
    return truth, judged, unseen


def match(truth: Sequence[GameEvent], judged: Sequence[GameEvent], tolerance_ns: int) -> tuple[int, int, int, int]:
    """(matched, the largest time difference in ms, extras, goals with the right scorer) of one kind."""
    left = list(judged)
    matched = worst = scorers = 0
    for event in truth:
        nearest = min(left, key=lambda e: abs(e.stamp_ns - event.stamp_ns), default=None)
        if nearest is None or abs(nearest.stamp_ns - event.stamp_ns) > tolerance_ns:
            continue
        left.remove(nearest)
        matched += 1
        worst = max(worst, abs(nearest.stamp_ns - event.stamp_ns))
        scorers += event.kind is GameEventKind.GOAL and scorer_of(event) == scorer_of(nearest)
    return matched, round(worst / 1e6), len(left), scorers


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--seconds', type=float, default=60.0, help='simulated seconds of play per seed')
    parser.add_argument('--seeds', type=int, nargs='+', default=[1, 2])
    parser.add_argument('--tolerance', type=float, default=0.05, help='s between a true event and the referee\'s')
    args = parser.parse_args(argv)
    truth: list[GameEvent] = []
    judged: list[GameEvent] = []
    unseen = 0
    started = time.perf_counter()
    for seed in args.seeds:
        t, j, u = judge(seed, args.seconds)
        offset = seed * 10**15  # keep the seeds' events apart when matching
        truth += [GameEvent(stamp_ns=e.stamp_ns + offset, game=e.game, kind=e.kind, x=e.x, y=e.y) for e in t]
        judged += [GameEvent(stamp_ns=e.stamp_ns + offset, game=e.game, kind=e.kind, x=e.x, y=e.y) for e in j]
        unseen += u
    print(f'{len(args.seeds)} x {args.seconds:g} s of play, head camera and tracker, in {time.perf_counter() - started:.0f} s; '
          f'{unseen} frames with the puck in play and not seen')
    print(f'{"kind":<10} {"truth":>6} {"referee":>8} {"matched":>8} {"worst (ms)":>11} {"extra":>6} {"scorer":>7}')
    ok = True
    for kind in KINDS:
        t = [e for e in truth if e.kind is kind]
        j = [e for e in judged if e.kind is kind]
        matched, worst, extra, scorers = match(t, j, round(args.tolerance * 1e9))
        scorer = f'{scorers}/{len(t)}' if kind is GameEventKind.GOAL else ''
        print(f'{kind.value:<10} {len(t):6d} {len(j):8d} {matched:8d} {worst:11d} {extra:6d} {scorer:>7}')
        ok = ok and matched == len(t) and extra == 0
    return 0 if ok else 1


if __name__ == '__main__':
    sys.exit(main())
