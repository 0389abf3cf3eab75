from setuptools import find_packages, setup

package_name = 'lfo_primitives_ros'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='LfO Robotics engineering',
    maintainer_email='engineering@lfo-robotics.dev',
    description='Recognition, selection, controllers, learning, drivers and bags.',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'maze_driver = lfo_primitives_ros.nodes.maze_driver:main',
            'arm_driver = lfo_primitives_ros.nodes.arm_driver:main',
            'bag_record = lfo_primitives_ros.nodes.bag_record:main',
            'bag_play = lfo_primitives_ros.nodes.bag_play:main',
            'recognize_demonstrations = lfo_primitives_ros.nodes.recognize_demonstrations:main',
            'primitive_recognizer = lfo_primitives_ros.nodes.primitive_recognizer:main',
            'primitive_selector = lfo_primitives_ros.nodes.primitive_selector:main',
            'practice_learner = lfo_primitives_ros.nodes.practice_learner:main',
            'primitive_controller = lfo_primitives_ros.nodes.primitive_controller:main',
            'primitive_controllers = lfo_primitives_ros.nodes.primitive_controller:main_all',
            'game_report = lfo_primitives_ros.nodes.game_report:main',
            'scene_markers = lfo_primitives_ros.nodes.scene_markers:main',
            'referee = lfo_primitives_ros.nodes.referee:main',
            'hockey_baseline = lfo_primitives_ros.nodes.hockey_baseline:main',
        ],
    },
)
