"""The air hockey table: its size, goals, puck, mallets, rims and the noise of play, from one YAML file.

Every part of the cell that needs the table's geometry (physics, rules, the person, the camera, the
baseline) reads the same file, so they agree on where the rims and the goals are. The file, in SI units
and the ``table`` frame (origin at the surface centre, x towards the person's end, y to the robot's left,
z up; the robot's goal at x = -length/2, the person's at +length/2)::

    schema: lfo_hockey_table
    version: 1
    name: robot_air_hockey_challenge
    surface: {length: m, width: m}                  # the playing surface inside the rims
    goal_width: m                                    # the opening in each end rim, centred on y = 0
    rim: {thickness: m, height: m, restitution: 0..1, tangential_retention: 0..1}
    puck: {radius: m, height: m, mass: kg, decay_per_s: 1/s}
    mallet: {radius: m, height: m, mass: kg, restitution: 0..1}
    noise: {restitution_sd: 1, angle_sd_rad: rad, acceleration_sd: m/s^2, period_s: s}   # optional; zero noise if absent

``decay_per_s`` is the puck's linear speed damping on the air cushion (v(t) = v0 exp(-decay t)); the
restitutions are normal speed out over in (a mallet's relative to the mallet), the retention tangential
speed out over in. :func:`load_table` rejects a malformed file with an error naming the file and the key.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

__all__ = ['PhysicsNoise', 'Table', 'TableError', 'load_table']

SCHEMA = 'lfo_hockey_table'
VERSION = 1


class TableError(ValueError):
    """A table file that does not describe a playable table."""


@dataclass(frozen=True, slots=True, kw_only=True)
class PhysicsNoise:
    """Seeded randomness of play (the paper's simulator had it; the learning curves' floor comes from it).

    Every impact's normal restitution is scaled by ``1 + N(0, restitution_sd)`` and its outgoing
    direction turned by ``N(0, angle_sd_rad)``; the puck feels a random acceleration of
    ``acceleration_sd`` per axis, drawn anew every ``period_s`` (uneven air flow).
    """

    restitution_sd: float = 0.0
    angle_sd_rad: float = 0.0
    acceleration_sd: float = 0.0
    period_s: float = 0.02

    @property
    def silent(self) -> bool:
        return self.restitution_sd == 0.0 and self.angle_sd_rad == 0.0 and self.acceleration_sd == 0.0


@dataclass(frozen=True, slots=True, kw_only=True)
class Table:
    name: str
    source: Path | None
    length: float
    """Along x, between the end rims' inner faces (m)."""
    width: float
    """Along y, between the side rims' inner faces (m)."""
    goal_width: float
    rim_thickness: float
    rim_height: float
    rim_restitution: float
    rim_tangential_retention: float
    puck_radius: float
    puck_height: float
    puck_mass: float
    puck_decay_per_s: float
    mallet_radius: float
    mallet_height: float
    mallet_mass: float
    mallet_restitution: float
    noise: PhysicsNoise = field(default_factory=PhysicsNoise)

    @property
    def robot_goal_x(self) -> float:
        return -self.length / 2

    @property
    def person_goal_x(self) -> float:
        return self.length / 2

    def in_goal_mouth(self, y: float) -> bool:
        """Whether a puck centred at ``y`` fits through a goal opening (it may touch no post)."""
        return abs(y) <= self.goal_width / 2 - self.puck_radius

    def on_table(self, x: float, y: float) -> bool:
        """Whether the point is over the playing surface (inside the rims' inner faces)."""
        return abs(x) <= self.length / 2 and abs(y) <= self.width / 2


# What each section holds and the range each value must lie in (closed unless open_low).
_Range = tuple[float, float, bool]
_SECTIONS: dict[str, dict[str, _Range]] = {
    'surface': {'length': (0.2, 5.0, False), 'width': (0.2, 3.0, False)},
    'rim': {'thickness': (0.0, 0.5, True), 'height': (0.0, 0.2, True), 'restitution': (0.0, 1.0, False),
            'tangential_retention': (0.0, 1.0, False)},
    'puck': {'radius': (0.0, 0.2, True), 'height': (0.0, 0.1, True), 'mass': (0.0, 1.0, True),
             'decay_per_s': (0.0, 10.0, False)},
    'mallet': {'radius': (0.0, 0.3, True), 'height': (0.0, 0.2, True), 'mass': (0.0, 5.0, True),
               'restitution': (0.0, 1.0, False)},
    'noise': {'restitution_sd': (0.0, 0.5, False), 'angle_sd_rad': (0.0, 0.5, False),
              'acceleration_sd': (0.0, 10.0, False), 'period_s': (0.0, 1.0, True)},
}
_KEYS = {'schema', 'version', 'name', 'goal_width', *_SECTIONS}
_OPTIONAL = {'noise'}


def _number(value: Any, key: str, where: str, bounds: _Range) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise TableError(f'{where}: {key} must be a finite number, not {value!r}')
    low, high, open_low = bounds
    if value < low or value > high or (open_low and value == low):
        raise TableError(f"{where}: {key} = {value} is outside {'(' if open_low else '['}{low}, {high}]")
    return float(value)


def _section(document: Mapping[str, Any], name: str, where: str) -> dict[str, float]:
    section = document[name]
    expected = _SECTIONS[name]
    if not isinstance(section, Mapping):
        raise TableError(f'{where}: {name} must be a mapping with {", ".join(expected)}')
    unknown = sorted(set(section) - set(expected))
    missing = [key for key in expected if key not in section]
    if unknown or missing:
        problem = f'unknown key(s) {", ".join(f"{name}.{k}" for k in unknown)}' if unknown else \
            f'missing key(s) {", ".join(f"{name}.{k}" for k in missing)}'
        raise TableError(f'{where}: {problem}')
    return {key: _number(section[key], f'{name}.{key}', where, bounds) for key, bounds in expected.items()}


def parse_table(document: Any, *, where: str, source: Path | None = None) -> Table:
    """The table a parsed YAML document describes; ``where`` names it in errors."""
    if not isinstance(document, Mapping):
        raise TableError(f'{where}: expected a mapping at the top level')
    unknown = sorted(set(document) - _KEYS)
    if unknown:
        raise TableError(f'{where}: unknown key(s) {", ".join(unknown)}')
    missing = sorted(_KEYS - _OPTIONAL - set(document))
    if missing:
        raise TableError(f'{where}: missing key(s) {", ".join(missing)}')
    if document['schema'] != SCHEMA or document['version'] != VERSION:
        raise TableError(f"{where}: schema {document['schema']!r} version {document['version']!r} is not {SCHEMA!r} "
                         f'version {VERSION}')
    surface, rim, puck, mallet = (_section(document, name, where) for name in ('surface', 'rim', 'puck', 'mallet'))
    noise = PhysicsNoise(**_section(document, 'noise', where)) if 'noise' in document else PhysicsNoise()
    goal_width = _number(document['goal_width'], 'goal_width', where, (0.0, math.inf, True))
    if goal_width >= surface['width']:
        raise TableError(f"{where}: goal_width {goal_width} m is not narrower than the table (surface.width "
                         f"{surface['width']} m)")
    if goal_width <= 2 * puck['radius']:
        raise TableError(f"{where}: goal_width {goal_width} m does not let the puck (puck.radius {puck['radius']} m) through")
    if 2 * (puck['radius'] + mallet['radius']) >= min(surface['length'] / 2, surface['width']):
        raise TableError(f'{where}: puck.radius and mallet.radius leave no room to play on a half of the table')
    return Table(
        name=str(document['name']), source=source, length=surface['length'], width=surface['width'],
        goal_width=goal_width, rim_thickness=rim['thickness'], rim_height=rim['height'],
        rim_restitution=rim['restitution'], rim_tangential_retention=rim['tangential_retention'],
        puck_radius=puck['radius'], puck_height=puck['height'], puck_mass=puck['mass'],
        puck_decay_per_s=puck['decay_per_s'], mallet_radius=mallet['radius'], mallet_height=mallet['height'],
        mallet_mass=mallet['mass'], mallet_restitution=mallet['restitution'], noise=noise,
    )


def load_table(path: str | Path) -> Table:
    path = Path(path)
    try:
        document = yaml.safe_load(path.read_text())
    except (OSError, yaml.YAMLError) as error:
        raise TableError(f'{path}: cannot read the table: {error}') from None
    return parse_table(document, where=str(path), source=path)
