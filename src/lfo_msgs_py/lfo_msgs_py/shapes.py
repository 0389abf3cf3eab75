"""Shapes a person can look at (RViz, Foxglove): what a task draws of its scene, independent of the wire.

A task describes its surface (walls, holes, the goal), its tracked objects and what its agent
intends as :class:`Shape` values in plain Python; :func:`lfo_msgs_py.codecs.shapes_to_marker_array`
is the one place they become ``visualization_msgs/MarkerArray``. So a task's drawing is testable
without ROS, and every task's markers follow the same conventions (namespaces, ids, frames).

Lengths are metres in the surface frame the shapes are drawn in (``board`` or ``table``, see
:mod:`lfo_msgs_py.frames`), z up from the surface; colours are RGBA in [0, 1]. A shape that could
not be drawn (a non-finite coordinate, a size that is not positive, an arrow of no length) is
refused when it is made, with the reason, rather than reaching a viewer as an invisible marker.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass

__all__ = [
    'Point3',
    'Rgba',
    'Shape',
    'ShapeKind',
    'arrow',
    'box',
    'cylinder',
    'line_strip',
    'sphere',
    'text',
]

Point3 = tuple[float, float, float]
Rgba = tuple[float, float, float, float]


class ShapeKind(enum.Enum):
    """What is drawn, and how :attr:`Shape.size` reads for it.

    BOX: extents along x, y, z. CYLINDER: diameters along x and y, height along z (its axis is z).
    SPHERE: diameters. LINE_STRIP: ``(line width, 0, 0)`` through :attr:`Shape.points`.
    ARROW: ``(shaft diameter, head diameter, head length)`` from the first point to the second.
    TEXT: ``(0, 0, height of a capital letter)``, facing the viewer, centred on the position.
    """

    BOX = 'box'
    CYLINDER = 'cylinder'
    SPHERE = 'sphere'
    LINE_STRIP = 'line_strip'
    ARROW = 'arrow'
    TEXT = 'text'


_SOLIDS = (ShapeKind.BOX, ShapeKind.CYLINDER, ShapeKind.SPHERE)


@dataclass(frozen=True, slots=True, kw_only=True)
class Shape:
    """One thing to draw. ``group`` names what it shows (``walls``, ``marble``, ``sub_goal``).

    Shapes of one group are one marker namespace, which viewers list and let a person switch off.
    Solids and text are placed by ``position`` and turned by ``yaw`` about z; line strips and
    arrows go through ``points`` instead.
    """

    group: str
    kind: ShapeKind
    size: Point3
    rgba: Rgba
    position: Point3 = (0.0, 0.0, 0.0)
    yaw: float = 0.0
    points: tuple[Point3, ...] = ()
    text: str = ''

    def __post_init__(self) -> None:
        where = f'{self.kind.value} shape of {self.group!r}'
        if not self.group:
            raise ValueError(f'{where}: a shape needs a group')
        numbers = (*self.size, *self.rgba, *self.position, self.yaw, *(c for p in self.points for c in p))
        if not all(math.isfinite(n) for n in numbers):
            raise ValueError(f'{where}: every coordinate, size and colour must be finite')
        if not all(0.0 <= c <= 1.0 for c in self.rgba):
            raise ValueError(f'{where}: colour {self.rgba} is not RGBA within [0, 1]')
        positive = {ShapeKind.LINE_STRIP: self.size[:1], ShapeKind.ARROW: self.size[:2],
                    ShapeKind.TEXT: self.size[2:]}.get(self.kind, self.size)
        if not all(s > 0.0 for s in positive):
            raise ValueError(f'{where}: size {self.size} must be positive where it is read')
        if self.kind is ShapeKind.LINE_STRIP and len(self.points) < 2:
            raise ValueError(f'{where}: a line strip needs at least 2 points')
        if self.kind is ShapeKind.ARROW and (len(self.points) != 2 or self.points[0] == self.points[1]):
            raise ValueError(f'{where}: an arrow needs 2 distinct points, tail and head')
        if self.kind in (*_SOLIDS, ShapeKind.TEXT) and self.points:
            raise ValueError(f'{where}: placed by its position, it takes no points')
        if (self.kind is ShapeKind.TEXT) != bool(self.text):
            raise ValueError(f'{where}: text is for text shapes, and they need some')


def box(group: str, centre: Point3, extents: Point3, rgba: Rgba, *, yaw: float = 0.0) -> Shape:
    return Shape(group=group, kind=ShapeKind.BOX, position=centre, size=extents, rgba=rgba, yaw=yaw)


def cylinder(group: str, centre: Point3, diameter: float, height: float, rgba: Rgba) -> Shape:
    """An upright disc or post: ``centre`` is the middle of its axis."""
    return Shape(group=group, kind=ShapeKind.CYLINDER, position=centre, size=(diameter, diameter, height), rgba=rgba)


def sphere(group: str, centre: Point3, diameter: float, rgba: Rgba) -> Shape:
    return Shape(group=group, kind=ShapeKind.SPHERE, position=centre, size=(diameter, diameter, diameter), rgba=rgba)


def line_strip(group: str, points: tuple[Point3, ...], width: float, rgba: Rgba) -> Shape:
    return Shape(group=group, kind=ShapeKind.LINE_STRIP, points=points, size=(width, 0.0, 0.0), rgba=rgba)


def arrow(group: str, tail: Point3, head: Point3, shaft: float, rgba: Rgba) -> Shape:
    """An arrow with a head twice as wide as the shaft and three times as long: it reads as an arrow when short."""
    return Shape(group=group, kind=ShapeKind.ARROW, points=(tail, head), size=(shaft, 2 * shaft, 3 * shaft), rgba=rgba)


def text(group: str, at: Point3, words: str, height: float, rgba: Rgba) -> Shape:
    return Shape(group=group, kind=ShapeKind.TEXT, position=at, text=words, size=(0.0, 0.0, height), rgba=rgba)
