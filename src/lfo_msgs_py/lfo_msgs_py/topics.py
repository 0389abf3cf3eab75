"""Every topic of the graph, with its standard message type and its quality of service.

Names are fixed here, once, so that external tools (``ros2 bag record``, rviz, other teams' nodes)
can rely on them and no node spells a topic of its own. Message types are standard
common_interfaces types chosen for their meaning; where none fits, the topic carries a
``std_msgs/msg/String`` holding one of the versioned envelopes of :mod:`lfo_msgs_py.envelope`.

This module does not import rclpy: the QoS of a topic is described by :class:`QosKind`, and
:func:`lfo_msgs_py.ros.qos.qos_profile` turns it into an rclpy profile inside a node.
"""

from __future__ import annotations

import enum
import importlib
import re
from dataclasses import dataclass

__all__ = [
    'ALL_TOPICS',
    'CAMERA_IMAGE',
    'CAMERA_INFO',
    'CLOCK',
    'DIAGNOSTICS',
    'HOCKEY_GAME_EVENTS',
    'HOCKEY_HEAD_COMMANDS',
    'HOCKEY_JOINT_STATES',
    'HOCKEY_PADDLE_STATE',
    'HOCKEY_PADDLE_TRAJECTORY',
    'MAZE_GAME_EVENTS',
    'MAZE_JOINT_STATES',
    'MAZE_KNOBS',
    'MAZE_TILT_COMMANDS',
    'PRIMITIVE_ACTIVE',
    'PRIMITIVE_INSTANCES',
    'PRIMITIVE_STATUS',
    'SCENE_AGENT_MARKERS',
    'SCENE_MARKERS',
    'SIM_BOARD',
    'SIM_GAME_EVENTS',
    'SIM_HOCKEY_GAME_EVENTS',
    'SIM_HOCKEY_JOINTS',
    'SIM_HOCKEY_PUT_PUCK',
    'SIM_INTENT',
    'VISION_DEBUG_IMAGE',
    'QosKind',
    'TopicSpec',
    'find_topic',
    'sim_object_topic',
    'vision_topic',
]

_NAME_TOKEN = re.compile(r'^[A-Za-z][A-Za-z0-9_]*$')


class QosKind(enum.Enum):
    """How a topic trades loss against latency; each kind maps to one rclpy profile.

    SENSOR_DATA: best effort, keep last 30. Camera images, where a late frame is worth less than
        the next one (the ROS sensor-data profile, but half a second deep: a subscriber held up that
        long loses no frame).
    STATE: reliable, keep last 10. Estimated and measured state at 60-200 Hz that bags record
        and learners replay, so none of it should be lost on a healthy link.
    COMMAND: reliable, keep last 1. Actuator set-points: only the newest one may ever act.
    LATCHED: reliable, transient local, keep last 1. The current value of something that changes
        rarely (the active primitive), delivered to late joiners.
    EVENTS: reliable, transient local, keep last 100. Discrete events that must not be lost
        (games started and ended, primitive outcomes and instances), replayed to late joiners.
    CLOCK: reliable, keep last 1, what rclpy's time source subscribes with.
    DIAGNOSTICS: reliable, keep last 10, as diagnostic_updater publishes.
    """

    SENSOR_DATA = 'sensor_data'
    STATE = 'state'
    COMMAND = 'command'
    LATCHED = 'latched'
    EVENTS = 'events'
    CLOCK = 'clock'
    DIAGNOSTICS = 'diagnostics'


@dataclass(frozen=True, kw_only=True)
class TopicSpec:
    """One topic: its absolute name, the ROS interface it carries and its QoS kind.

    ``msg_type`` is the interface name as ROS spells it (``sensor_msgs/msg/Image``), the form
    rosbag2 metadata and ``ros2 topic info`` use; :meth:`msg_class` imports the Python class.
    """

    name: str
    msg_type: str
    qos: QosKind
    description: str
    simulation_only: bool = False

    def msg_class(self) -> type:
        """Import the message class, so modules that only need names never load type support."""
        package, _, message = self.msg_type.split('/')
        cls: type = getattr(importlib.import_module(f'{package}.msg'), message)
        return cls


def find_topic(name: str) -> TopicSpec | None:
    """The graph's definition of a topic by its name, including per-object topics; None if unknown."""
    for topic in ALL_TOPICS:
        if topic.name == name:
            return topic
    for prefix, make in (('/vision/', vision_topic), ('/sim/', sim_object_topic)):
        if name.startswith(prefix) and name.count('/') == 2:
            try:
                return make(name[len(prefix):])
            except ValueError:
                return None
    return None


def _object_name(name: str) -> str:
    if not _NAME_TOKEN.match(name):
        raise ValueError(
            f'object name {name!r} is not a valid ROS name token '
            '(a letter, then letters, digits or underscores)'
        )
    return name


def vision_topic(object_name: str) -> TopicSpec:
    """The tracked state of one object (``marble``, ``puck``, ...) in the board or table frame."""
    return TopicSpec(
        name=f'/vision/{_object_name(object_name)}',
        msg_type='nav_msgs/msg/Odometry',
        qos=QosKind.STATE,
        description=(
            f'Position and velocity of {object_name} estimated by blob_tracker, in the board or '
            'table frame (m, m/s), stamped with the camera image it came from.'
        ),
    )


def sim_object_topic(object_name: str) -> TopicSpec:
    """Ground truth of one simulated object, for tests and benchmarks only."""
    return TopicSpec(
        name=f'/sim/{_object_name(object_name)}',
        msg_type='nav_msgs/msg/Odometry',
        qos=QosKind.STATE,
        description=f'Simulator ground truth of {object_name} (m, m/s); never exists on a real cell.',
        simulation_only=True,
    )


CAMERA_IMAGE = TopicSpec(
    name='/camera/image_raw',
    msg_type='sensor_msgs/msg/Image',
    qos=QosKind.SENSOR_DATA,
    description="The cell's camera images (the maze's overhead camera, the humanoid's head camera), 640x480 bgr8 at 60 Hz.",
)
CAMERA_INFO = TopicSpec(
    name='/camera/camera_info',
    msg_type='sensor_msgs/msg/CameraInfo',
    qos=QosKind.SENSOR_DATA,
    description="Intrinsics of the cell's camera, one per image, with the same stamp.",
)
VISION_DEBUG_IMAGE = TopicSpec(
    name='/vision/debug_image',
    msg_type='sensor_msgs/msg/Image',
    qos=QosKind.SENSOR_DATA,
    description='Camera images annotated by blob_tracker with its estimates and the markers (off by default).',
)
MAZE_JOINT_STATES = TopicSpec(
    name='/maze/joint_states',
    msg_type='sensor_msgs/msg/JointState',
    qos=QosKind.STATE,
    description='Board tilt from the motor encoders: joints board_tilt_x, board_tilt_y (rad, rad/s).',
)
MAZE_KNOBS = TopicSpec(
    name='/maze/knobs',
    msg_type='sensor_msgs/msg/JointState',
    qos=QosKind.STATE,
    description="The person's knobs: joints knob_x, knob_y (rad).",
)
MAZE_TILT_COMMANDS = TopicSpec(
    name='/maze/tilt_controller/commands',
    msg_type='std_msgs/msg/Float64MultiArray',
    qos=QosKind.COMMAND,
    description=(
        'Board tilt set-point [tilt_x, tilt_y] (rad), the convention of ros2_control forward '
        'command controllers; the maze driver enforces its limits on every one.'
    ),
)
MAZE_GAME_EVENTS = TopicSpec(
    name='/maze/game_events',
    msg_type='std_msgs/msg/String',
    qos=QosKind.EVENTS,
    description=('Games started, goals, falls, stuck marbles and resumptions (GameEvent envelope), as the referee '
                 'judges them from what the cell observes.'),
)
HOCKEY_JOINT_STATES = TopicSpec(
    name='/hockey/joint_states',
    msg_type='sensor_msgs/msg/JointState',
    qos=QosKind.STATE,
    description=("The humanoid's measured joints (arm and head, names as in config/hockey/humanoid.urdf; rad, rad/s), "
                 'published by arm_driver from the joint controller; what robot_state_publisher takes on a robot PC.'),
)
HOCKEY_PADDLE_TRAJECTORY = TopicSpec(
    name='/hockey/paddle_trajectory',
    msg_type='trajectory_msgs/msg/MultiDOFJointTrajectory',
    qos=QosKind.COMMAND,
    description=("Where the robot's paddle should be, in the table frame: points with position (m), velocity (m/s) and "
                 'time from the header stamp, joint name "paddle"; arm_driver enforces the arm\'s limits on every one.'),
)
HOCKEY_PADDLE_STATE = TopicSpec(
    name='/hockey/paddle_state',
    msg_type='nav_msgs/msg/Odometry',
    qos=QosKind.STATE,
    description=("The robot's paddle pose and velocity in the table frame, from forward kinematics of the measured joints "
                 '(arm_driver), child frame "paddle".'),
)
HOCKEY_HEAD_COMMANDS = TopicSpec(
    name='/hockey/head_controller/commands',
    msg_type='std_msgs/msg/Float64MultiArray',
    qos=QosKind.COMMAND,
    description='Head set-point [head_pan, head_tilt] (rad), the convention of ros2_control forward command controllers.',
)
HOCKEY_GAME_EVENTS = TopicSpec(
    name='/hockey/game_events',
    msg_type='std_msgs/msg/String',
    qos=QosKind.EVENTS,
    description='Serves, goals (detail names the scorer), re-serves and the score (GameEvent envelope).',
)
SIM_HOCKEY_JOINTS = TopicSpec(
    name='/sim/hockey/joint_states',
    msg_type='sensor_msgs/msg/JointState',
    qos=QosKind.STATE,
    description="Simulator ground truth of the humanoid's joints (rad, rad/s); never exists on a real cell.",
    simulation_only=True,
)
SIM_HOCKEY_GAME_EVENTS = TopicSpec(
    name='/sim/hockey/game_events',
    msg_type='std_msgs/msg/String',
    qos=QosKind.EVENTS,
    description=("The simulator's own record of play from ground truth (GameEvent envelope); never exists on a real "
                 'cell.'),
    simulation_only=True,
)
PRIMITIVE_ACTIVE = TopicSpec(
    name='/primitives/active',
    msg_type='std_msgs/msg/String',
    qos=QosKind.LATCHED,
    description='The primitive the selector has chosen and its sub-goal (ActivePrimitive envelope).',
)
PRIMITIVE_STATUS = TopicSpec(
    name='/primitives/status',
    msg_type='std_msgs/msg/String',
    qos=QosKind.EVENTS,
    description='How each executed primitive ended, reported by its controller (PrimitiveOutcome).',
)
PRIMITIVE_INSTANCES = TopicSpec(
    name='/primitives/instances',
    msg_type='std_msgs/msg/String',
    qos=QosKind.EVENTS,
    description='Primitive instances recognised in observed play (PrimitiveInstance envelope).',
)
SCENE_MARKERS = TopicSpec(
    name='/scene/markers',
    msg_type='visualization_msgs/msg/MarkerArray',
    qos=QosKind.LATCHED,
    description=(
        "The task's surface for RViz and Foxglove: board, walls, holes, goal, reference path (scene_markers), "
        'one array replacing all before it, kept for late joiners and bags.'
    ),
)
SCENE_AGENT_MARKERS = TopicSpec(
    name='/scene/agent_markers',
    msg_type='visualization_msgs/msg/MarkerArray',
    qos=QosKind.LATCHED,
    description=(
        'The tracked objects and the active primitive with its sub-goal (scene_markers), on change at a '
        'modest rate, each array replacing all before it.'
    ),
)
CLOCK = TopicSpec(
    name='/clock',
    msg_type='rosgraph_msgs/msg/Clock',
    qos=QosKind.CLOCK,
    description='Simulated time, for nodes started with use_sim_time:=true.',
)
DIAGNOSTICS = TopicSpec(
    name='/diagnostics',
    msg_type='diagnostic_msgs/msg/DiagnosticArray',
    qos=QosKind.DIAGNOSTICS,
    description='Health of every node and device (rates, latencies, link and calibration state).',
)
SIM_BOARD = TopicSpec(
    name='/sim/board',
    msg_type='sensor_msgs/msg/JointState',
    qos=QosKind.STATE,
    description='Simulator ground truth of the board tilt (rad, rad/s); never exists on a real cell.',
    simulation_only=True,
)
SIM_GAME_EVENTS = TopicSpec(
    name='/sim/maze/game_events',
    msg_type='std_msgs/msg/String',
    qos=QosKind.EVENTS,
    description=("The simulator's own judgement of its games from ground truth (GameEvent envelope): the reference "
                 "the referee's /maze/game_events are measured against; never exists on a real cell."),
    simulation_only=True,
)
SIM_HOCKEY_PUT_PUCK = TopicSpec(
    name='/sim/hockey/put_puck',
    msg_type='geometry_msgs/msg/PointStamped',
    qos=QosKind.COMMAND,
    description=("Where the hockey simulator's drill scene puts the puck down at rest (table frame, m; z unused): "
                 'a SERVED event on /sim/hockey/game_events says it was, a warning and /diagnostics why not; '
                 'never exists on a real cell.'),
    simulation_only=True,
)
SIM_INTENT = TopicSpec(
    name='/sim/demonstrator/intent',
    msg_type='std_msgs/msg/String',
    qos=QosKind.EVENTS,
    description="The scripted demonstrator's intended primitive from each stamp on (IntentLabel envelope).",
    simulation_only=True,
)

ALL_TOPICS: tuple[TopicSpec, ...] = (
    CAMERA_IMAGE,
    CAMERA_INFO,
    VISION_DEBUG_IMAGE,
    MAZE_JOINT_STATES,
    MAZE_KNOBS,
    MAZE_TILT_COMMANDS,
    MAZE_GAME_EVENTS,
    HOCKEY_JOINT_STATES,
    HOCKEY_PADDLE_TRAJECTORY,
    HOCKEY_PADDLE_STATE,
    HOCKEY_HEAD_COMMANDS,
    HOCKEY_GAME_EVENTS,
    PRIMITIVE_ACTIVE,
    PRIMITIVE_STATUS,
    PRIMITIVE_INSTANCES,
    SCENE_MARKERS,
    SCENE_AGENT_MARKERS,
    CLOCK,
    DIAGNOSTICS,
    SIM_BOARD,
    SIM_GAME_EVENTS,
    SIM_INTENT,
    SIM_HOCKEY_JOINTS,
    SIM_HOCKEY_GAME_EVENTS,
    SIM_HOCKEY_PUT_PUCK,
)
"""The fixed topics; per-object topics come from :func:`vision_topic` and :func:`sim_object_topic`."""
