"""Shapes: what can be drawn is accepted, what a viewer would draw wrongly or not at all is refused with the reason."""

from __future__ import annotations

import math
import re

import pytest

from lfo_msgs_py.shapes import Shape, ShapeKind, arrow, box, cylinder, line_strip, sphere, text

RED = (1.0, 0.0, 0.0, 1.0)


def test_the_helpers_read_sizes_as_the_kinds_document() -> None:
    assert cylinder('holes', (0.1, 0.0, 0.0), 0.015, 0.001, RED).size == (0.015, 0.015, 0.001)
    assert sphere('marble', (0.0, 0.0, 0.0064), 0.0128, RED).size == (0.0128, 0.0128, 0.0128)
    assert line_strip('path', ((0, 0, 0), (1, 0, 0)), 0.002, RED).size == (0.002, 0.0, 0.0)
    assert arrow('v', (0, 0, 0), (0.03, 0, 0), 0.001, RED).size == (0.001, 0.002, 0.003)
    assert text('label', (0, 0, 0.02), 'guide', 0.008, RED).size == (0.0, 0.0, 0.008)
    assert box('walls', (0, 0, 0.005), (0.2, 0.005, 0.01), RED, yaw=0.5).yaw == 0.5


@pytest.mark.parametrize(
    ('make', 'reason'),
    [
        (lambda: box('walls', (math.nan, 0, 0), (0.1, 0.1, 0.1), RED), 'finite'),
        (lambda: box('walls', (0, 0, 0), (0.1, 0.0, 0.1), RED), 'must be positive'),
        (lambda: box('', (0, 0, 0), (0.1, 0.1, 0.1), RED), 'needs a group'),
        (lambda: sphere('marble', (0, 0, 0), 0.01, (1.0, 0.0, 0.0, 1.5)), 'within [0, 1]'),
        (lambda: line_strip('path', ((0, 0, 0),), 0.002, RED), 'at least 2 points'),
        (lambda: line_strip('path', ((0, 0, 0), (1, 0, 0)), 0.0, RED), 'must be positive'),
        (lambda: arrow('v', (0, 0, 0), (0, 0, 0), 0.001, RED), '2 distinct points'),
        (lambda: arrow('v', (0, 0, 0), (0, 0, math.inf), 0.001, RED), 'finite'),
        (lambda: text('label', (0, 0, 0), '', 0.01, RED), 'need some'),
        (lambda: Shape(group='walls', kind=ShapeKind.BOX, size=(1, 1, 1), rgba=RED, text='wall'), 'text is for text'),
        (lambda: Shape(group='walls', kind=ShapeKind.BOX, size=(1, 1, 1), rgba=RED, points=((0, 0, 0), (1, 0, 0))),
         'takes no points'),
    ],
)
def test_shapes_a_viewer_cannot_draw_are_refused(make, reason: str) -> None:
    with pytest.raises(ValueError, match=re.escape(reason)):
        make()

