"""Where the tracker's markers come from: the surface's layout file, or its own parameter, never both."""

from __future__ import annotations

from pathlib import Path

import pytest

from lfo_vision.config import surface_markers
from support.ros_graph import REPO_ROOT

CORNERS = [-0.1, 0.1, 0.1, 0.1, 0.1, -0.1, -0.1, -0.1]


def test_the_markers_are_read_from_the_layout_a_relative_path_from_the_installed_config() -> None:
    installed = surface_markers({'layout': 'maze/layouts/serpentine.yaml'})
    assert installed == surface_markers({'layout': str(REPO_ROOT / 'config' / 'maze' / 'layouts' / 'serpentine.yaml')})
    assert installed == [-0.135, 0.1125, 0.135, 0.1125, 0.135, -0.1125, -0.135, -0.1125]
    assert surface_markers({'markers': CORNERS, 'layout': ''}) == CORNERS  # a surface file without markers: hockey


def test_a_layout_that_cannot_give_the_markers_is_named(tmp_path: Path) -> None:
    with pytest.raises(ValueError, match=r"parameter 'layout': cannot read the markers from .*none\.yaml"):
        surface_markers({'layout': str(tmp_path / 'none.yaml')})
    unmarked = tmp_path / 'unmarked.yaml'
    unmarked.write_text('name: plain\nwalls: []\n')
    with pytest.raises(ValueError, match=r"unmarked\.yaml lists no markers as \[\[x, y\], \.\.\.\]"):
        surface_markers({'layout': str(unmarked)})
    unmarked.write_text('markers: [[0, 0], [1, 1]]\n')
    with pytest.raises(ValueError, match='expected x, y of 4 or more markers'):
        surface_markers({'layout': str(unmarked)})


def test_markers_given_twice_or_not_at_all_are_refused() -> None:
    with pytest.raises(ValueError, match='give the markers once'):
        surface_markers({'markers': CORNERS, 'layout': 'maze/layouts/serpentine.yaml'})
    with pytest.raises(ValueError, match="'markers' or 'layout'"):
        surface_markers({'markers': [], 'layout': ''})
