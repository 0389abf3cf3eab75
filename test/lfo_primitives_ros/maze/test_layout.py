"""Layout files: the shipped mazes are playable and use every primitive; malformed files are named."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from lfo_primitives_ros.maze.layout import LayoutError, load_layout
from support.ros_graph import REPO_ROOT

LAYOUTS = REPO_ROOT / 'config' / 'maze' / 'layouts'
SHIPPED = LAYOUTS / 'serpentine.yaml'
PRIMITIVES = {'roll_to_corner', 'roll_off_wall', 'guide', 'roll_from_wall', 'leave_corner'}


def test_the_shipped_layout_is_a_brio_sized_maze_with_every_primitive_in_its_plans() -> None:
    layout = load_layout(SHIPPED)
    assert (layout.width, layout.height) == (0.276, 0.231)
    assert len(layout.holes) >= 10
    assert {m.kind for plan in layout.demonstrations for m in plan.steps} == PRIMITIVES
    assert 0.7 < layout.path.length < 1.0


@pytest.mark.parametrize('name', ['serpentine', 'narrow'])
def test_each_shipped_layout_has_three_plans_that_take_both_of_its_routes(name: str) -> None:
    layout = load_layout(LAYOUTS / f'{name}.yaml')
    assert [plan.name for plan in layout.demonstrations] == ['quick', 'steady', 'careful']
    assert len({plan.route for plan in layout.demonstrations}) == 2
    speeds = [dict(plan.style)['speed'] for plan in layout.demonstrations]
    assert speeds == sorted(speeds, reverse=True)  # quick, then steady, then careful
    assert layout.plan('careful') is layout.demonstrations[2]
    with pytest.raises(KeyError, match=r"no demonstration plan 'reckless' .*quick, steady, careful"):
        layout.plan('reckless')


def test_the_narrow_layout_has_5_cm_lanes_between_5_mm_walls_on_the_same_board() -> None:
    narrow, serpentine = load_layout(LAYOUTS / 'narrow.yaml'), load_layout(SHIPPED)
    assert (narrow.width, narrow.height, narrow.markers) == (serpentine.width, serpentine.height, serpentine.markers)
    inner = sorted({(w.y_min, w.y_max) for w in narrow.walls[4:]}, reverse=True)
    assert all(y1 - y0 == pytest.approx(0.005) for y0, y1 in inner)
    edges = [0.1095, *[y for pair in inner for y in reversed(pair)], -0.1095]
    lanes = [edges[i] - edges[i + 1] for i in range(0, len(edges), 2)]
    assert len(lanes) == 4 and all(0.048 <= lane <= 0.053 for lane in lanes), lanes


def test_a_single_plan_file_reads_as_one_plan_named_default(tmp_path: Path) -> None:
    document = yaml.safe_load(SHIPPED.read_text())
    document['demonstration'] = document.pop('demonstrations')[1]['steps']
    path = tmp_path / 'layout.yaml'
    path.write_text(yaml.safe_dump(document))
    (plan,) = load_layout(path).demonstrations
    assert (plan.name, plan.route, plan.style) == ('default', '', ())
    assert plan.steps == load_layout(SHIPPED).plan('steady').steps


def test_progress_grows_along_the_path_and_stays_in_its_lane() -> None:
    path = load_layout(SHIPPED).path
    samples = [path.progress(*path.point_at(s)) for s in (0.0, 0.1, 0.3, 0.5, 0.7, path.length)]
    assert samples == pytest.approx([0.0, 0.1, 0.3, 0.5, 0.7, path.length], abs=1e-9)
    # Just below the upper inner wall, in the middle lane: not credited with the top lane above it.
    assert path.progress(-0.05, 0.028, near=0.4) > 0.35


def _variant(tmp_path: Path, change) -> Path:
    document = yaml.safe_load(SHIPPED.read_text())
    change(document)
    path = tmp_path / 'layout.yaml'
    path.write_text(yaml.safe_dump(document))
    return path


@pytest.mark.parametrize(
    ('change', 'reason'),
    [
        (lambda d: d.pop('holes'), 'missing key(s) holes'),
        (lambda d: d.update(color='red'), 'unknown key(s) color'),
        (lambda d: d.update(version=2), "is not 'lfo_maze_layout' version 1"),
        (lambda d: d['walls'].append([0.1, 0.1, 0.05, 0.12]), 'walls[6] needs x_min < x_max'),
        (lambda d: d['walls'].append([0.1, 0.1, 0.5, 0.12]), 'walls[6] lies outside the board'),
        (lambda d: d['holes'].append([0.0, 0.0375, 0.0075]), 'holes[12] at (0.0, 0.0375) overlaps a wall'),
        (lambda d: d['holes'].append([0.0, 'x', 0.0075]), "holes[12]: 'x' is not a finite number"),
        (lambda d: d['holes'].append([0.0, 0.0]), 'holes[12]: expected a list of 3 numbers'),
        (lambda d: d.update(start=[-0.085, 0.068]), 'the start (-0.085, 0.068) is inside a wall or over a hole'),
        (lambda d: d.update(markers=d['markers'][:3]), 'markers must list 4 points'),
        (lambda d: d['path'].insert(1, [0.0, 0.0375]), 'path[1] (0.0, 0.0375) is closer to a wall'),
        (lambda d: d['path'].pop(), 'the path must end inside the goal'),
        (lambda d: d['demonstrations'][0]['steps'].insert(0, {'kind': 'guide'}),
         'demonstrations[0].steps[0]: expected {kind, to, press}'),
        (lambda d: d['demonstrations'][0].update(hurry=1), 'demonstrations[0]: expected {name, route, style, steps}'),
        (lambda d: d['demonstrations'][1].update(name='quick'), 'plan names must be unique'),
        (lambda d: d['demonstrations'][0]['style'].update(speed='fast'), "demonstrations[0].style: 'fast' is not"),
        (lambda d: d.update(demonstration=d['demonstrations'][0]['steps']), 'give demonstration (one plan) or'),
    ],
)
def test_malformed_layouts_are_rejected_naming_the_problem(tmp_path: Path, change, reason: str) -> None:
    path = _variant(tmp_path, change)
    with pytest.raises(LayoutError) as error:
        load_layout(path)
    assert reason in str(error.value)
    assert str(path) in str(error.value)


def test_a_missing_or_unparsable_file_is_named(tmp_path: Path) -> None:
    with pytest.raises(LayoutError, match=r'cannot read layout .*nope\.yaml'):
        load_layout(tmp_path / 'nope.yaml')
    bad = tmp_path / 'bad.yaml'
    bad.write_text('walls: [unclosed')
    with pytest.raises(LayoutError, match='not valid YAML'):
        load_layout(bad)
