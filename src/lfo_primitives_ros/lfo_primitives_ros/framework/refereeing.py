"""What every task's referee shares: the rule of an object seen staying somewhere, and its parameters' checks.

A referee knows an object was put somewhere (the maze's marble at the start, a puck served) only by
seeing it stay there a moment; vision drops frames, so a short gap in the sightings does not end
the stay, a long one does (:class:`Dwell`). Its parameters are durations and distances, every one
positive, and a frame the sightings must be in (:func:`check_positive`), taken from a node's values
by field name (:func:`params_from_values`).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import fields
from typing import Any, TypeVar

from lfo_msgs_py.values import ObjectState

__all__ = ['Dwell', 'check_positive', 'params_from_values']

P = TypeVar('P')


def check_positive(params: object) -> None:
    """ValueError unless every field of the dataclass ``params`` is a positive number, and ``frame_id`` names a frame."""
    for item in fields(params):  # type: ignore[arg-type]  # a dataclass instance, as every caller's is
        value = getattr(params, item.name)
        if item.name != 'frame_id' and not (math.isfinite(value) and value > 0):
            raise ValueError(f'{item.name} ({value}) must be a positive number')
    if not getattr(params, 'frame_id', 'frame'):
        raise ValueError('frame_id must name a frame')


def params_from_values(cls: type[P], values: Mapping[str, Any]) -> P:
    """The dataclass ``cls`` from a node's or a file's values, by field name (others are not its)."""
    return cls(**{item.name: values[item.name] for item in fields(cls) if item.name in values})  # type: ignore[arg-type]


class Dwell:
    """Since when the object has been seen inside a circle, without a gap in the sightings longer than ``max_gap_ns``.

    The circle is ``radius`` around ``centre``, or around the first of the sightings (where the object
    came to rest) when there is no centre. ``after_loss``: that first sighting was the object's return
    after it was gone.
    """

    def __init__(self, radius: float, max_gap_ns: int, centre: tuple[float, float] | None = None) -> None:
        self.radius, self.max_gap_ns, self.centre = radius, max_gap_ns, centre
        self.first: ObjectState | None = None
        self.after_loss = False
        self._last_ns = 0

    def update(self, state: ObjectState, *, lost: bool) -> None:
        first, centre = self.first, self.centre
        goes_on = first is not None and not lost and state.stamp_ns - self._last_ns <= self.max_gap_ns and \
            math.dist((state.x, state.y), centre or (first.x, first.y)) <= self.radius
        if not goes_on:
            inside = centre is None or math.dist((state.x, state.y), centre) <= self.radius
            self.first, self.after_loss = (state, lost) if inside else (None, False)
        self._last_ns = state.stamp_ns

    def lasted(self, duration_ns: int) -> bool:
        return self.first is not None and self._last_ns - self.first.stamp_ns >= duration_ns
