"""The simulated cell: several quiet periods at once are what as many single periods are."""

from __future__ import annotations

from lfo_primitives_ros.hockey.table import load_table
from lfo_sim_bridge.hockey.cell import CellParams, SimulatedHockeyCell, Snapshot
from lfo_sim_bridge.hockey.rules import ROBOT, RulesParams
from support.ros_graph import REPO_ROOT

TABLE = load_table(REPO_ROOT / 'config' / 'hockey' / 'table.yaml')
PARAMS = CellParams(person_plays=False, keep_contacts=True, rules=RulesParams(first_server=ROBOT))


def served(seed: int) -> SimulatedHockeyCell:
    cell = SimulatedHockeyCell(TABLE, None, None, camera=None, params=PARAMS, seed=seed)
    cell.step()
    cell.physics.place_puck(-0.6, 0.3, 1.2, 1.5)  # towards the side rim: a bounce inside a frame
    return cell


def frames(cell: SimulatedHockeyCell, until_s: float, *, quietly: bool) -> tuple[list[Snapshot], int]:
    seen, blocks = [], 0
    while cell.time_s < until_s:
        periods = cell.quiet_periods(until_s) if quietly else 0
        if periods:
            events, snapshot = cell.step_quietly(periods)
            blocks += 1
        else:
            events, snapshot = cell.step()
        assert not events
        if snapshot is not None:
            seen.append(snapshot)
    return seen, blocks


def test_quiet_periods_taken_at_once_give_the_frames_and_impacts_of_single_periods() -> None:
    one, two = served(4), served(4)
    single, _ = frames(one, 0.5, quietly=False)
    bulk, blocks = frames(two, 0.5, quietly=True)
    assert blocks > 10
    assert [(s.time_s, s.puck, s.robot_paddle, s.person_paddle) for s in bulk] == \
        [(s.time_s, s.puck, s.robot_paddle, s.person_paddle) for s in single]
    assert two.record.contacts == one.record.contacts and any(c.kind == 'rim' for c in one.record.contacts)
    assert (two.periods, two.time_s) == (one.periods, one.time_s)


def test_no_quiet_periods_near_the_centre_line_or_past_the_bound() -> None:
    cell = served(1)
    assert cell.quiet_periods(10.0) >= 2
    assert cell.quiet_periods(cell.time_s + 0.004) == 0
    cell.physics.place_puck(-0.02, 0.0, 1.0, 0.0)
    assert cell.quiet_periods(10.0) == 0
