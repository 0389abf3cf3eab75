"""Board variants: the robot's board differs from the simulated board the person's demonstrations were played on.

A real board differs from its model by small amounts in many places: it is levelled by a sensor
with a finite resolution, its gears have play and its motors lag, its surface and walls are not the
modelled wood, the marble is another one, the camera's calibration is a little off. A variant file
(``config/maze/variants/*.yaml``, each documenting its physical ranges) names those differences; every
value left out stays nominal, so the nominal board is the variant that says nothing.

The file is a ROS parameter file for ``maze_sim`` (``--params-file``: the node declares every
``variant.*`` parameter of :data:`FIELDS`), and ``maze_practice --variant FILE`` reads the same file
with :func:`load_variant`. Both check the same names, types and ranges, so a misspelt key or a value
out of its range is refused by both, naming the key, instead of silently leaving the board nominal.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

from lfo_msgs_py.paramfile import node_parameters
from lfo_sim_bridge.maze.cell import CellParams

__all__ = ['FIELDS', 'NOMINAL', 'PREFIX', 'BoardVariant', 'VariantError', 'VariantField', 'load_variant',
           'variant_from_values']

PREFIX = 'variant.'
_NODE = 'maze_sim'


class VariantError(ValueError):
    """A variant file or value that cannot be used (the message names the file and key)."""


@dataclass(frozen=True, kw_only=True)
class VariantField:
    """One variant parameter: ``variant.<section>.<attribute>`` sets that attribute of the cell's section."""

    section: str
    """``marble`` (:class:`MarbleParams`), ``board`` (:class:`BoardParams`) or ``camera`` (:class:`CameraError`)."""
    attribute: str
    low: float
    high: float
    description: str

    @property
    def key(self) -> str:
        return f'{PREFIX}{self.section}.{self.attribute}'

    @property
    def nominal(self) -> float | tuple[float, float]:
        value: float | tuple[float, float] = getattr(getattr(CellParams(), self.section), self.attribute)
        return value

    @property
    def pair(self) -> bool:
        """Whether the value is one per tilt axis (or board axis): two numbers."""
        return isinstance(self.nominal, tuple)


FIELDS: tuple[VariantField, ...] = (
    VariantField(section='marble', attribute='rolling_resistance', low=0.0, high=0.05,
                 description='Rolling resistance (times g) of the marble on the board surface.'),
    VariantField(section='marble', attribute='static_resistance', low=0.0, high=0.05,
                 description='In-plane pull (times g) a marble at rest needs to start rolling.'),
    VariantField(section='marble', attribute='restitution', low=0.0, high=1.0,
                 description='Normal restitution of a wall impact.'),
    VariantField(section='marble', attribute='wall_friction', low=0.0, high=1.0,
                 description='Coulomb friction of a wall impact on the tangential velocity.'),
    VariantField(section='marble', attribute='radius_m', low=0.0, high=0.012,
                 description="The marble's radius (m); 0: the layout's marble."),
    VariantField(section='board', attribute='time_constant_s', low=0.005, high=0.5,
                 description="The tilt motors' time constant (s): how slowly their rate follows the drive."),
    VariantField(section='board', attribute='deadband', low=0.0, high=0.2,
                 description='Smallest motor effort that moves a motor (static friction of the drive).'),
    VariantField(section='board', attribute='backlash_rad', low=0.0, high=0.02,
                 description='Total play (rad of board tilt) between a motor, where its encoder is, and the board.'),
    VariantField(section='board', attribute='level_bias_rad', low=-0.02, high=0.02,
                 description='What the level sensor reads on a truly level board (rad, x and y tilt): '
                             'levelling leaves the board tilted by minus this.'),
    VariantField(section='camera', attribute='offset_m', low=-0.02, high=0.02,
                 description='Shift (m, board x and y) of where the camera sees the marble.'),
    VariantField(section='camera', attribute='scale_error', low=-0.1, high=0.1,
                 description="Relative scale error of the camera's board-plane mapping."),
    VariantField(section='camera', attribute='rotation_rad', low=-0.1, high=0.1,
                 description="Rotation (rad) of the camera's board-plane mapping about the board's centre."),
)

_TEXT = ('name', 'description')
"""Every variant says what it is and why its values are plausible; a file without them is refused."""


@dataclass(frozen=True, kw_only=True)
class BoardVariant:
    name: str
    description: str
    cell: CellParams
    """The nominal cell's parameters with the variant's differences."""
    source: Path | None = None


NOMINAL = BoardVariant(name='nominal', description="the simulated board the demonstrations were played on",
                       cell=CellParams())


def _checked(field: VariantField, value: Any) -> float | tuple[float, float]:
    """A variant value of the field's type and within its range, as the parameter's value; else VariantError."""
    items = value if field.pair else [value]
    if field.pair and not (isinstance(value, (list, tuple)) and len(value) == 2):
        raise VariantError(f"'{field.key}': expected two numbers [x, y], got {value!r}")
    for item in items:
        # A ROS parameter file types its values: an integer given for a double is refused by maze_sim, so here too.
        if isinstance(item, bool) or not isinstance(item, float):
            raise VariantError(f"'{field.key}': {item!r} is not a floating-point number (write 0.0, not 0)")
        if not (math.isfinite(item) and field.low <= item <= field.high):
            raise VariantError(f"'{field.key}': {item!r} is outside [{field.low}, {field.high}] ({field.description})")
    return (float(items[0]), float(items[1])) if field.pair else float(items[0])


def variant_from_values(values: Mapping[str, Any], *, base: CellParams | None = None,
                        source: Path | None = None) -> BoardVariant:
    """The variant that flat parameter values (``variant.board.backlash_rad`` ...) describe, over ``base``.

    ``name`` and ``description`` are required; every other key must be one of :data:`FIELDS`.
    """
    where = f'{source}: ' if source else ''
    fields = {field.key: field for field in FIELDS}
    unknown = sorted(set(values) - set(fields) - {PREFIX + t for t in _TEXT})
    if unknown:
        raise VariantError(f"{where}unknown variant parameter(s) {', '.join(unknown)}; "
                           f"known: {', '.join(PREFIX + t for t in _TEXT)}, {', '.join(fields)}")
    text = {}
    for name in _TEXT:
        value = values.get(PREFIX + name)
        if not isinstance(value, str) or not value.strip():
            raise VariantError(f"{where}'{PREFIX}{name}' is missing: a variant says what it is and why it is plausible")
        text[name] = value.strip()
    cell = base or CellParams()
    changes: dict[str, dict[str, float | tuple[float, float]]] = {}
    for key, value in values.items():
        if key in fields:
            field = fields[key]
            try:
                changes.setdefault(field.section, {})[field.attribute] = _checked(field, value)
            except VariantError as error:
                raise VariantError(f'{where}{error}') from None
    try:
        sections = {section: dataclasses.replace(getattr(cell, section), **attributes)
                    for section, attributes in changes.items()}
        cell = dataclasses.replace(cell, **sections)
    except ValueError as error:  # a combination the parameter classes refuse (e.g. backlash beyond the stops)
        raise VariantError(f'{where}{error}') from None
    return BoardVariant(name=text['name'], description=text['description'], cell=cell, source=source)


def load_variant(path: Path, *, base: CellParams | None = None) -> BoardVariant:
    """The variant of a ``maze_sim`` parameter file (``maze_sim: ros__parameters: variant: ...``)."""
    try:
        document = yaml.safe_load(path.read_text())
    except (OSError, yaml.YAMLError) as error:
        raise VariantError(f'{path}: cannot read the variant file: {error}') from None
    flat = node_parameters(document if isinstance(document, dict) else None, _NODE)
    if not any(key.startswith(PREFIX) for key in flat):
        raise VariantError(f"{path}: not a variant file: expected '{_NODE}: ros__parameters: variant: ...'")
    others = sorted(key for key in flat if not key.startswith(PREFIX))
    if others:  # the harness sets the rest itself; a file that sets them would mean another run under maze_sim
        raise VariantError(f'{path}: a variant file holds only variant.* parameters, not {", ".join(others)}')
    return variant_from_values(flat, base=base, source=path)
