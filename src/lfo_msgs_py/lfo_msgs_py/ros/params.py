"""Declaring a node's parameters with descriptors and ranges, and failing clearly when one is bad.

Every node lists its parameters as :class:`Param` values and declares them in one call. A value
from a YAML file or ``-p`` that is out of range, of the wrong type, not one of the allowed choices,
or missing where there is no default raises :class:`ParameterError` naming the parameter and the
reason; :func:`lfo_msgs_py.ros.runner.run_node` turns that into a logged error and exit code 2.
Ranges stay in the descriptors, so ``ros2 param describe`` shows them and rclpy also rejects
out-of-range changes made while the node runs.
"""

from __future__ import annotations

import types
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor
from rclpy.exceptions import ParameterException
from rclpy.node import Node
from rclpy.parameter import Parameter

__all__ = ['Param', 'ParamValue', 'ParameterError', 'declare_parameters']

ParamValue = bool | int | float | str | Sequence[int] | Sequence[float] | Sequence[str]
"""What a parameter may be given as (rclpy takes an array as a list or a tuple)."""

_TYPES: dict[type | types.GenericAlias, Parameter.Type] = {
    bool: Parameter.Type.BOOL,
    int: Parameter.Type.INTEGER,
    float: Parameter.Type.DOUBLE,
    str: Parameter.Type.STRING,
    list[int]: Parameter.Type.INTEGER_ARRAY,
    list[float]: Parameter.Type.DOUBLE_ARRAY,
    list[str]: Parameter.Type.STRING_ARRAY,
}


class ParameterError(ValueError):
    """A parameter that is missing, mistyped or outside its allowed values."""


@dataclass(frozen=True, kw_only=True)
class Param:
    """One parameter. ``default=None`` makes it required: the node will not start without it.

    ``low``/``high`` bound numbers (inclusive); ``choices`` lists the allowed strings.
    ``read_only`` parameters can only be set at start-up, which is what most of a node's
    configuration should be: a rate or a frame changed mid-run would silently desynchronise it.
    """

    name: str
    type: type | types.GenericAlias
    """bool, int, float, str, or list[int], list[float], list[str] for arrays."""
    description: str
    default: ParamValue | None = None
    low: float | None = None
    high: float | None = None
    choices: tuple[str, ...] = ()
    length: int | None = None
    """For arrays: the number of elements required."""
    read_only: bool = True

    def descriptor(self) -> ParameterDescriptor:
        limits = ''
        if self.low is not None or self.high is not None:
            limits = f' Range [{self.low}, {self.high}].'
        if self.choices:
            limits = f' One of {", ".join(self.choices)}.'
        descriptor = ParameterDescriptor(
            name=self.name,
            type=_TYPES[self.type].value,
            description=self.description + limits,
            read_only=self.read_only,
        )
        if self.type is float and self.low is not None and self.high is not None:
            descriptor.floating_point_range = [
                FloatingPointRange(from_value=float(self.low), to_value=float(self.high), step=0.0)
            ]
        if self.type is int and self.low is not None and self.high is not None:
            descriptor.integer_range = [IntegerRange(from_value=int(self.low), to_value=int(self.high), step=1)]
        return descriptor

    def check(self, value: Any) -> None:
        """Checks rclpy's descriptors cannot express: choices, half-open ranges, array lengths."""
        if isinstance(value, (list, tuple)):
            if self.length is not None and len(value) != self.length:
                raise ParameterError(f"parameter '{self.name}': expected {self.length} values, got {len(value)}")
            for item in value:
                self._check_scalar(item)
            return
        self._check_scalar(value)

    def _check_scalar(self, value: Any) -> None:
        if self.choices and value not in self.choices:
            raise ParameterError(f"parameter '{self.name}': {value!r} is not one of {', '.join(self.choices)}")
        if self.low is not None and value < self.low:
            raise ParameterError(f"parameter '{self.name}': {value!r} is below the minimum {self.low}")
        if self.high is not None and value > self.high:
            raise ParameterError(f"parameter '{self.name}': {value!r} is above the maximum {self.high}")


def declare_parameters(node: Node, params: Sequence[Param]) -> dict[str, Any]:
    """Declare ``params`` on ``node`` and return their values by name, or raise ParameterError.

    The values are ``Any`` because each is of its own Param's ``type``, which only the run time knows.
    """
    values: dict[str, Any] = {}
    for param in params:
        # An empty list says nothing of its elements' type (rclpy would take it for a byte array and
        # refuse a file's list of doubles): declare the type, and the empty default when nothing was given.
        empty = isinstance(param.default, (list, tuple)) and not param.default
        default = _TYPES[param.type] if param.default is None or empty else param.default
        try:
            value = node.declare_parameter(param.name, default, param.descriptor()).value
        except ParameterException as error:
            raise ParameterError(f"parameter '{param.name}': {error}") from None
        if value is None and empty:
            value = []
        if value is None:
            raise ParameterError(
                f"parameter '{param.name}' is required ({param.description}); "
                f'set it in the parameter file or with -p {param.name}:=VALUE'
            )
        if not isinstance(value, (bool, int, float, str)):
            value = list(value)  # rclpy gives arrays as array.array
        param.check(value)
        values[param.name] = value
    return values
