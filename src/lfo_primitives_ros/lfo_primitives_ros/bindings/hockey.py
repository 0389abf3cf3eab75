"""The air hockey task's binding: what the framework's shared nodes need to serve the hockey cell.

ISSUE-13 SKELETON (branch h13-base): every field marked PENDING is filled by the helper named beside
it; nothing marked PENDING may reach main.
"""

from __future__ import annotations

from typing import Any, NoReturn

from lfo_msgs_py import codecs, topics
from lfo_msgs_py.ros.params import ParameterError
from lfo_primitives_ros.bindings import TaskBinding
from lfo_primitives_ros.hockey import task

__all__ = ['BINDING']

PUCK = topics.vision_topic('puck')


def _pending(part: str) -> Any:
    def fail(*_: Any, **__: Any) -> NoReturn:
        raise ParameterError(f'the hockey binding has no {part} yet (issue 13 work in progress)')
    return fail



BINDING = TaskBinding(
    name='hockey',
    kinds=task.KINDS,
    state_names=task.STATE_NAMES,
    game_events=topics.HOCKEY_GAME_EVENTS,
    # The robot's paddle is mostly below the head camera's view: where it was comes from the arm (its joints and
    # their forward kinematics, /hockey/paddle_state), the tracker's rare sightings of it are kept too.
    demonstration_topics=(PUCK.name, topics.vision_topic('robot_paddle').name, topics.vision_topic('person_paddle').name,
                          topics.HOCKEY_JOINT_STATES.name, topics.HOCKEY_PADDLE_STATE.name, topics.HOCKEY_GAME_EVENTS.name),
    observe=_pending('observations'),                      # PENDING hockey-recognition
    command_topic=topics.HOCKEY_PADDLE_TRAJECTORY,
    command_to_msg=codecs.paddle_trajectory_to_msg,
    controller_params=(),                                  # PENDING hockey-agent
    make_controller=_pending('controllers'),               # PENDING hockey-agent
    recognizer_params=(),                                  # PENDING hockey-recognition
    make_recognizer=_pending('recogniser'),                # PENDING hockey-recognition
    recognizer_inputs=(),                                  # PENDING hockey-recognition
    referee_object='puck',
    referee_clock=topics.HOCKEY_JOINT_STATES,              # hockey-cell may choose another
    referee_clock_stamp=_pending('referee clock'),         # PENDING hockey-cell
    referee_params=(),                                     # PENDING hockey-cell
    make_referee=_pending('referee'),                      # PENDING hockey-cell
    tracked_objects=('puck', 'robot_paddle', 'person_paddle'),
    scene_params=(),                                       # PENDING hockey-cell
    make_scene=_pending('scene drawing'),                  # PENDING hockey-cell
)
