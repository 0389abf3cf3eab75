"""``scene_markers``: what the cell sees and what the agent intends, as markers for RViz or Foxglove.

Task-generic: the task (``task:=maze``, see :mod:`lfo_primitives_ros.bindings`) brings its
drawing, its parameters (the maze's ``layout``) and the objects it tracks. The node publishes

- ``/scene/markers`` once at start: the task's surface (the maze: board, walls, holes, goal, start,
  reference path), latched, so an RViz started later and a bag recorder get it;
- ``/scene/agent_markers``: each tracked object where ``/vision/<object>`` last put it (dropped
  once unseen for ``object_timeout_s``), and the active primitive of ``/primitives/active`` with
  its sub-goal; at most ``rate_hz``, and only when the picture changed.

Every array replaces everything drawn before on its topic. In RViz set the fixed frame to the
task's surface frame (``board``) and add a MarkerArray display per topic (Durability: Transient
Local for ``/scene/markers``). A bag of ``/scene/markers``, ``/vision/<object>`` and
``/primitives/active`` can be drawn again by replaying it with this node running.

    ros2 run lfo_primitives_ros scene_markers --ros-args -p layout:=maze/layouts/serpentine.yaml
"""

from __future__ import annotations

import sys
from functools import partial
from typing import Any

from rclpy.node import Node

from lfo_msgs_py import codecs, topics
from lfo_msgs_py.ros.diagnostics import DiagnosticsPublisher, Health, Level
from lfo_msgs_py.ros.endpoints import envelope_subscription, publisher, subscription
from lfo_msgs_py.ros.params import Param, declare_parameters
from lfo_msgs_py.ros.runner import run_node
from lfo_msgs_py.shapes import Shape
from lfo_msgs_py.values import ActivePrimitive, ObjectState
from lfo_primitives_ros.bindings import declare_task

PARAMS = (
    Param(name='rate_hz', type=float, default=10.0, low=0.1, high=60.0,
          description='The most often /scene/agent_markers is published; a person needs no more.'),
    Param(name='object_timeout_s', type=float, default=0.5, low=0.01, high=60.0,
          description='An object unseen for this long is no longer drawn.'),
)


class SceneMarkersNode(Node):
    def __init__(self) -> None:
        super().__init__('scene_markers')
        task = declare_task(self)
        config = declare_parameters(self, (*task.scene_params, *PARAMS))
        self._scene = task.make_scene(config)
        self._timeout_ns = round(config['object_timeout_s'] * 1e9)
        self._static = self._scene.static_shapes()
        self._static_pub = publisher(self, topics.SCENE_MARKERS)
        self._static_pub.publish(self._markers(self._static))
        self._agent_pub = publisher(self, topics.SCENE_AGENT_MARKERS)
        self._objects: dict[str, tuple[ObjectState, int]] = {}
        """Each object's last state, with when it arrived (the node's clock)."""
        self._decision: ActivePrimitive | None = None
        self._drawn: tuple[Shape, ...] | None = None
        self._rejected = 0
        self._published = 0
        for name in task.tracked_objects:
            subscription(self, topics.vision_topic(name), partial(self._on_object, name))
        envelope_subscription(self, topics.PRIMITIVE_ACTIVE, ActivePrimitive, self._on_decision)
        self.create_timer(1.0 / config['rate_hz'], self._publish)
        self._diagnostics = DiagnosticsPublisher(self, hardware_id='scene', tasks={'markers': self._health})
        self.get_logger().info(f'{len(self._static)} scene shapes on {topics.SCENE_MARKERS.name}, '
                               f"drawing {', '.join(task.tracked_objects)} and the active primitive "
                               f'on {topics.SCENE_AGENT_MARKERS.name}')

    def _markers(self, shapes: tuple[Shape, ...]) -> Any:
        return codecs.shapes_to_marker_array(shapes, frame_id=self._scene.frame_id,
                                             stamp_ns=self.get_clock().now().nanoseconds)

    def _on_object(self, name: str, msg: Any) -> None:
        try:
            state = codecs.object_state_from_msg(msg)
        except codecs.EncodingError as error:
            if not self._rejected:
                self.get_logger().warn(f'ignoring malformed /vision/{name} messages: {error} (logged once; counted)')
            self._rejected += 1
            return
        self._objects[name] = (state, self.get_clock().now().nanoseconds)

    def _on_decision(self, decision: ActivePrimitive) -> None:
        self._decision = decision

    def _publish(self) -> None:
        now = self.get_clock().now().nanoseconds
        seen = [state for state, arrived in self._objects.values() if now - arrived <= self._timeout_ns]
        shapes = tuple(shape for state in seen for shape in self._scene.object_shapes(state))
        if self._decision is not None:
            shapes += self._scene.decision_shapes(self._decision)
        if shapes == self._drawn:
            return
        self._agent_pub.publish(self._markers(shapes))
        self._drawn = shapes
        self._published += 1

    def _health(self) -> Health:
        drawn = self._drawn or ()
        values = {'scene_shapes': len(self._static), 'scene_readers': self._static_pub.get_subscription_count(),
                  'agent_readers': self._agent_pub.get_subscription_count(), 'agent_shapes': len(drawn),
                  'agent_arrays_published': self._published, 'rejected_messages': self._rejected,
                  'active': self._decision.kind or 'idle' if self._decision else 'none'}
        if self._rejected:
            return Health(level=Level.WARN, message='drawing; some object messages were malformed', values=values)
        return Health(level=Level.OK, message='drawing', values=values)


def main() -> None:
    sys.exit(run_node(SceneMarkersNode, name='scene_markers'))
