"""The one encoding for values that no standard message type means: a versioned JSON envelope.

Such values travel in ``std_msgs/msg/String``. The text is one JSON object::

    {"schema": "lfo/ActivePrimitive", "version": 2,
     "data": {"stamp_ns": 12000000, "sequence": 7, "kind": "roll_off_wall",
              "sub_goal": {"vx": 0.05, "bx": 0.01}, "time_limit_s": 2.0,
              "state": [0.1, 0.0, 0.0, 0.0, 0.0, 0.0], "basis": [12, 40], "basis_weights": [1.0, 0.3],
              "basis_distances": [0.004, 0.011], "expected_cost_s": 14.2}}

``schema`` names the value type, ``version`` its layout; ``data`` holds every field of the value's
dataclass in :mod:`lfo_msgs_py.values`, under the field's name: integers as JSON integers, floats
as finite JSON numbers, enums by their value, tuples as arrays, mappings as objects. JSON was
chosen over a packed numeric array so that ``ros2 topic echo`` and bag readers on any machine can
read it and a new field can be added with a version bump.

A reader accepts exactly the version it knows. Anything else (not JSON, another schema, another
version, a missing, unknown or mistyped field, NaN or infinity) raises :class:`EncodingError`
naming the schema and the field, so a node can log it and skip the message.
"""

from __future__ import annotations

import dataclasses
import enum
import json
import math
import typing
from functools import cache
from typing import Any, Protocol, TypeVar

__all__ = ['EncodingError', 'Envelope', 'decode', 'encode']


class EncodingError(ValueError):
    """A message that cannot be turned into (or made from) the value it claims to carry."""


class Envelope(Protocol):
    """A dataclass of :mod:`lfo_msgs_py.values` that travels as an envelope."""

    SCHEMA: typing.ClassVar[str]
    VERSION: typing.ClassVar[int]


E = TypeVar('E', bound=Envelope)


@cache
def _field_types(cls: type) -> dict[str, object]:
    hints = typing.get_type_hints(cls)
    return {f.name: hints[f.name] for f in dataclasses.fields(cls)}


def _number(value: object, where: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise EncodingError(f'{where}: expected a number, got {value!r}')
    number = float(value)
    if not math.isfinite(number):
        raise EncodingError(f'{where}: {value!r} is not finite')
    return number


def _to_json(value: Any, kind: object, where: str) -> Any:
    """The JSON form of one field, checked against its declared type."""
    origin = typing.get_origin(kind)
    if kind is float:
        return _number(value, where)
    if kind is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise EncodingError(f'{where}: expected an integer, got {value!r}')
        return value
    if kind is str:
        if not isinstance(value, str):
            raise EncodingError(f'{where}: expected a string, got {value!r}')
        return value
    if isinstance(kind, type) and issubclass(kind, enum.Enum):
        return kind(value).value
    if origin is tuple:
        item = typing.get_args(kind)[0]
        return [_to_json(v, item, f'{where}[{i}]') for i, v in enumerate(value)]
    if origin is dict:
        key_kind, item = typing.get_args(kind)
        return {_to_json(k, key_kind, where): _to_json(v, item, f'{where}.{k}') for k, v in value.items()}
    raise TypeError(f'{where}: no envelope encoding for type {kind!r}')


def _from_json(value: Any, kind: object, where: str) -> Any:
    """One field from its JSON form; the inverse of :func:`_to_json`."""
    origin = typing.get_origin(kind)
    if isinstance(kind, type) and issubclass(kind, enum.Enum):
        try:
            return kind(value)
        except ValueError:
            allowed = ', '.join(repr(m.value) for m in kind)
            raise EncodingError(f'{where}: {value!r} is not one of {allowed}') from None
    if origin is tuple:
        if not isinstance(value, list):
            raise EncodingError(f'{where}: expected an array, got {value!r}')
        item = typing.get_args(kind)[0]
        return tuple(_from_json(v, item, f'{where}[{i}]') for i, v in enumerate(value))
    if origin is dict:
        if not isinstance(value, dict):
            raise EncodingError(f'{where}: expected an object, got {value!r}')
        key_kind, item = typing.get_args(kind)
        return {
            _from_json(k, key_kind, where): _from_json(v, item, f'{where}.{k}') for k, v in value.items()
        }
    return _to_json(value, kind, where)


def _reject_constant(name: str) -> float:
    raise EncodingError(f'{name} is not a finite number')


def encode(value: Envelope) -> str:
    """The envelope text of ``value``; raises :class:`EncodingError` for non-finite numbers."""
    cls = type(value)
    data = {
        name: _to_json(getattr(value, name), kind, f'{cls.SCHEMA}.{name}')
        for name, kind in _field_types(cls).items()
    }
    return json.dumps(
        {'schema': cls.SCHEMA, 'version': cls.VERSION, 'data': data},
        allow_nan=False,
        separators=(',', ':'),
    )


def decode(text: str, cls: type[E]) -> E:
    """The value of type ``cls`` carried by envelope ``text``, or :class:`EncodingError`."""
    try:
        document = json.loads(text, parse_constant=_reject_constant)
    except json.JSONDecodeError as error:
        raise EncodingError(f'{cls.SCHEMA}: not valid JSON ({error})') from None
    if not isinstance(document, dict):
        raise EncodingError(f'{cls.SCHEMA}: expected a JSON object, got {type(document).__name__}')
    schema = document.get('schema')
    if schema != cls.SCHEMA:
        raise EncodingError(f'expected schema {cls.SCHEMA!r}, got {schema!r}')
    version = document.get('version')
    if version != cls.VERSION:
        raise EncodingError(
            f'{cls.SCHEMA}: version {version!r} is not supported (this reader knows version {cls.VERSION})'
        )
    data = document.get('data')
    if not isinstance(data, dict):
        raise EncodingError(f'{cls.SCHEMA}: "data" must be a JSON object')
    types = _field_types(cls)
    unknown = sorted(set(data) - set(types))
    if unknown:
        raise EncodingError(f'{cls.SCHEMA}: unknown field(s) {", ".join(unknown)}')
    missing = sorted(set(types) - set(data))
    if missing:
        raise EncodingError(f'{cls.SCHEMA}: missing field(s) {", ".join(missing)}')
    return cls(**{name: _from_json(data[name], kind, f'{cls.SCHEMA}.{name}') for name, kind in types.items()})
