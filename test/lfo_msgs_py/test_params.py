"""Parameter declaration: ranges in the descriptors, and a clear error naming a bad parameter."""

from __future__ import annotations

from collections.abc import Iterator

import pytest
import rclpy
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.signals import SignalHandlerOptions

from lfo_msgs_py.ros.params import Param, ParameterError, declare_parameters

RATE = Param(name='rate_hz', type=float, default=60.0, low=1.0, high=500.0, description='Frame rate.')
MODE = Param(name='mode', type=str, default='hold', choices=('teleop', 'agent', 'hold'), description='Mode.')
PORT = Param(name='port', type=str, description='Serial device.')
MIN_ONLY = Param(name='timeout_s', type=float, default=1.0, low=0.0, description='Timeout.')


@pytest.fixture
def make_node() -> Iterator:
    context = rclpy.Context()
    rclpy.init(context=context, signal_handler_options=SignalHandlerOptions.NO)
    nodes: list[Node] = []

    def make(**overrides: object) -> Node:
        node = Node('params_test', context=context,
                    parameter_overrides=[Parameter(k, value=v) for k, v in overrides.items()])
        nodes.append(node)
        return node

    yield make
    for node in nodes:
        node.destroy_node()
    context.try_shutdown()


def test_defaults_and_overrides_are_returned_by_name(make_node) -> None:
    node = make_node(rate_hz=120.0, port='/dev/ttyACM0')
    assert declare_parameters(node, [RATE, MODE, PORT]) == {'rate_hz': 120.0, 'mode': 'hold', 'port': '/dev/ttyACM0'}


def test_an_empty_list_default_takes_a_list_of_its_type_or_stays_empty(make_node) -> None:
    """rclpy types an empty list as a byte array; a file's list of doubles must still be accepted (marker_pixels)."""
    pixels = Param(name='pixels', type=list[float], default=[], description='Pixels.')
    assert declare_parameters(make_node(pixels=[1.5, 2.0]), [pixels]) == {'pixels': [1.5, 2.0]}
    assert declare_parameters(make_node(), [pixels]) == {'pixels': []}


def test_the_range_is_in_the_descriptor_for_ros2_param_describe(make_node) -> None:
    node = make_node()
    declare_parameters(node, [RATE])
    descriptor = node.describe_parameter('rate_hz')
    assert (descriptor.floating_point_range[0].from_value, descriptor.floating_point_range[0].to_value) == (1.0, 500.0)
    assert descriptor.read_only
    assert 'Range [1.0, 500.0]' in descriptor.description


@pytest.mark.parametrize(
    ('params', 'overrides', 'message'),
    [
        ([RATE], {'rate_hz': 1000.0}, "parameter 'rate_hz'"),
        ([RATE], {'rate_hz': 'fast'}, "parameter 'rate_hz'"),
        ([MODE], {'mode': 'auto'}, "parameter 'mode': 'auto' is not one of teleop, agent, hold"),
        ([PORT], {}, "parameter 'port' is required (Serial device.)"),
        ([MIN_ONLY], {'timeout_s': -1.0}, "parameter 'timeout_s': -1.0 is below the minimum 0.0"),
    ],
)
def test_bad_values_raise_an_error_naming_the_parameter(make_node, params, overrides, message) -> None:
    with pytest.raises(ParameterError) as error:
        declare_parameters(make_node(**overrides), params)
    assert message in str(error.value)
