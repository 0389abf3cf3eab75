"""Shot drills: shots at pucks at rest taken in the simulated cell, what an observer sees of them, the drills drawn."""

from __future__ import annotations

import itertools
import math
import statistics
from pathlib import Path

import pytest

from lfo_primitives_ros.hockey.controllers import ControllerParams, HockeyController
from lfo_primitives_ros.hockey.models import ExactModels
from lfo_primitives_ros.hockey.table import load_table
from lfo_sim_bridge.hockey.cell import Snapshot
from lfo_sim_bridge.hockey.drills import drills, shot_drill
from lfo_sim_bridge.hockey.experiment import driver_reach
from lfo_sim_bridge.hockey.in_process import KinematicHockey

CONFIG = Path(__file__).resolve().parents[3] / 'config' / 'hockey'
TABLE = load_table(CONFIG / 'table.yaml')
URDF = CONFIG / 'humanoid.urdf'


def controller(kind: str) -> HockeyController:
    return HockeyController(kind, TABLE, ExactModels(TABLE), driver_reach(URDF), ControllerParams())


def take(plant: str, count: int, kind: str) -> list:
    return [shot_drill(drill, controller(kind), table=TABLE, urdf=URDF, plant=plant)
            for drill in drills(count, seed=5, kinds=(kind,))]


def test_straight_shots_at_pucks_at_rest_cross_the_goal_line_near_their_targets() -> None:
    """Exact models, the table's noise, the driver's shaping on the kinematic plant: a few centimetres off."""
    shots = take('kinematic', 3, 'straight_shot')
    assert all(shot is not None and shot.error_m is not None for shot in shots), shots
    errors = [abs(shot.error_m) for shot in shots]
    assert statistics.fmean(errors) < 0.06 and max(errors) < 0.08, shots
    assert sum(shot.on_target for shot in shots) >= 2, shots


def test_a_straight_shot_through_the_real_arm_driver_goes_where_it_was_aimed() -> None:
    """The same shot with the humanoid's arm through the real driver (IK, servos, the arm's mass)."""
    (shot,) = take('arm', 1, 'straight_shot')
    assert shot is not None and shot.error_m is not None, shot
    assert abs(shot.error_m) < 0.1, shot


def test_the_observer_sees_every_camera_frame_from_the_puck_put_down_to_the_crossing() -> None:
    """A learner fed by the observer sees the puck at rest where the drill put it, the strike, and the flight."""
    (drill,) = drills(1, seed=3, kinds=('straight_shot',))
    seen: list[Snapshot] = []
    shot = shot_drill(drill, controller('straight_shot'), table=TABLE, urdf=URDF, observer=seen.append)
    assert shot is not None and shot.crossed_y is not None, shot
    assert seen[0].puck is not None and seen[0].puck.x == pytest.approx(drill.puck[0], abs=1e-3) \
        and seen[0].puck.y == pytest.approx(drill.puck[1], abs=1e-3)
    gaps = [b.time_s - a.time_s for a, b in itertools.pairwise(seen)]
    assert min(gaps) >= 0.015 and max(gaps) <= 0.018, (min(gaps), max(gaps))  # 60 Hz, on whole milliseconds
    assert seen[0].time_s < shot.time_s < seen[-1].time_s
    last = [s.puck for s in seen if s.puck is not None][-1]
    assert last.x > TABLE.length / 2 - 0.2  # followed to the person's end


def test_one_kind_drawn_alone_gets_the_same_drills_as_beside_the_other() -> None:
    both = drills(6, seed=11)
    assert [d.kind for d in both].count('bank_shot') == 6
    for kind in ('straight_shot', 'bank_shot'):
        assert drills(6, seed=11, kinds=(kind,)) == [d for d in both if d.kind == kind]
    assert drills(6, seed=12, kinds=('straight_shot',)) != drills(6, seed=11, kinds=('straight_shot',))
    with pytest.raises(ValueError, match='defend_goal'):
        drills(1, seed=0, kinds=('defend_goal',))


def test_a_drill_stepped_one_period_at_a_time_takes_the_same_shot(monkeypatch: pytest.MonkeyPatch) -> None:
    """The kinematic plant's periods taken at once (its paddle at rest, the rules quiet) change nothing the drill sees."""
    drill = drills(2, seed=8, kinds=('bank_shot',))[1]
    fast: list[Snapshot] = []
    shot = shot_drill(drill, controller('bank_shot'), table=TABLE, urdf=URDF, observer=fast.append)
    step = KinematicHockey.step
    monkeypatch.setattr(KinematicHockey, 'step', lambda self, until_s=math.inf: step(self, until_s=-math.inf))
    slow: list[Snapshot] = []
    assert shot_drill(drill, controller('bank_shot'), table=TABLE, urdf=URDF, observer=slow.append) == shot
    assert shot is not None and shot.crossed_y is not None
    assert [(s.time_s, s.puck, s.robot_paddle) for s in fast[:len(slow)]] == [(s.time_s, s.puck, s.robot_paddle) for s in slow]
    assert len(slow) <= len(fast) <= len(slow) + 1
