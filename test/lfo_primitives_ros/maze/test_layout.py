"""Layout files: the shipped maze is playable and uses every primitive; malformed files are named."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from lfo_primitives_ros.maze.layout import LayoutError, load_layout
from support.ros_graph import REPO_ROOT

SHIPPED = REPO_ROOT / 'config' / 'maze' / 'layouts' / 'serpentine.yaml'
PRIMITIVES = {'roll_to_corner', 'roll_off_wall', 'guide', 'roll_from_wall', 'leave_corner'}


def test_the_shipped_layout_is_a_brio_sized_maze_with_every_primitive_in_its_plan() -> None:
    layout = load_layout(SHIPPED)
    assert (layout.width, layout.height) == (0.276, 0.231)
    assert len(layout.holes) >= 10
    assert {m.kind for m in layout.demonstration} == PRIMITIVES
    assert 0.7 < layout.path.length < 1.0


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
        (lambda d: d['demonstration'].insert(0, {'kind': 'guide'}), 'demonstration[0]: expected {kind, to, press}'),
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
