"""The fixed topic names other teams rely on, and what each carries."""

from __future__ import annotations

import pytest

from lfo_msgs_py import topics
from lfo_msgs_py.topics import QosKind


def test_the_fixed_names_and_types() -> None:
    assert {t.name: t.msg_type for t in topics.ALL_TOPICS} | {topics.vision_topic('marble').name: 'nav_msgs/msg/Odometry'} == {
        '/camera/image_raw': 'sensor_msgs/msg/Image',
        '/camera/camera_info': 'sensor_msgs/msg/CameraInfo',
        '/vision/marble': 'nav_msgs/msg/Odometry',
        '/vision/debug_image': 'sensor_msgs/msg/Image',
        '/maze/joint_states': 'sensor_msgs/msg/JointState',
        '/maze/knobs': 'sensor_msgs/msg/JointState',
        '/maze/tilt_controller/commands': 'std_msgs/msg/Float64MultiArray',
        '/maze/game_events': 'std_msgs/msg/String',
        '/hockey/joint_states': 'sensor_msgs/msg/JointState',
        '/hockey/paddle_trajectory': 'trajectory_msgs/msg/MultiDOFJointTrajectory',
        '/hockey/paddle_state': 'nav_msgs/msg/Odometry',
        '/hockey/head_controller/commands': 'std_msgs/msg/Float64MultiArray',
        '/hockey/game_events': 'std_msgs/msg/String',
        '/primitives/active': 'std_msgs/msg/String',
        '/primitives/status': 'std_msgs/msg/String',
        '/primitives/instances': 'std_msgs/msg/String',
        '/scene/markers': 'visualization_msgs/msg/MarkerArray',
        '/scene/agent_markers': 'visualization_msgs/msg/MarkerArray',
        '/clock': 'rosgraph_msgs/msg/Clock',
        '/diagnostics': 'diagnostic_msgs/msg/DiagnosticArray',
        '/sim/board': 'sensor_msgs/msg/JointState',
        '/sim/maze/game_events': 'std_msgs/msg/String',
        '/sim/demonstrator/intent': 'std_msgs/msg/String',
        '/sim/hockey/joint_states': 'sensor_msgs/msg/JointState',
        '/sim/hockey/game_events': 'std_msgs/msg/String',
        '/sim/hockey/put_puck': 'geometry_msgs/msg/PointStamped',
    }


def test_every_message_type_imports() -> None:
    for topic in (*topics.ALL_TOPICS, topics.vision_topic('puck'), topics.sim_object_topic('marble')):
        assert topic.msg_class().__name__ == topic.msg_type.rsplit('/', 1)[1]


def test_images_use_sensor_data_qos_and_ground_truth_is_marked() -> None:
    assert topics.CAMERA_IMAGE.qos is QosKind.SENSOR_DATA
    simulation_only = {t.name for t in topics.ALL_TOPICS if t.simulation_only}
    assert simulation_only == {t.name for t in topics.ALL_TOPICS if t.name.startswith('/sim/')}
    assert topics.sim_object_topic('marble').simulation_only


def test_camera_images_are_best_effort_and_half_a_second_deep() -> None:
    """A subscriber that falls behind by up to 30 frames at 60 Hz loses none; a slow one never holds up the camera."""
    from rclpy.qos import ReliabilityPolicy

    from lfo_msgs_py.ros.qos import qos_profile

    profile = qos_profile(topics.CAMERA_IMAGE)
    assert profile.reliability is ReliabilityPolicy.BEST_EFFORT
    assert profile.depth >= 30


@pytest.mark.parametrize('name', ['', '1marble', 'marble/x', 'mar ble'])
def test_object_names_must_be_ros_name_tokens(name: str) -> None:
    with pytest.raises(ValueError, match='not a valid ROS name token'):
        topics.vision_topic(name)


def test_the_readme_documents_every_topic() -> None:
    from support.ros_graph import REPO_ROOT

    readme = (REPO_ROOT / 'README.md').read_text()
    missing = [t.name for t in topics.ALL_TOPICS if f'`{t.name}`' not in readme and f'`{t.name},' not in readme]
    assert missing == []
