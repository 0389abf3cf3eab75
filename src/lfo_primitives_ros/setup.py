from glob import glob

from setuptools import find_packages, setup

package_name = 'lfo_primitives_ros'

# config/ is a link to the workspace's top-level config/, so that cell descriptions, parameter
# files, layouts and the DDS profile have one home and are installed where `cell`, launch files
# and `ros2 run ... --params-file` find them.
setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        ('share/' + package_name + '/launch', glob('launch/*.launch.py')),
        *[
            ('share/' + package_name + '/' + folder, glob(folder + '/*.*'))
            for folder in sorted({p.rsplit('/', 1)[0] for p in glob('config/**/*.*', recursive=True)})
        ],
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='LfO Robotics engineering',
    maintainer_email='engineering@lfo-robotics.dev',
    description='Recognition, selection, controllers, learning, drivers, bags and cell bring-up.',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'cell = lfo_primitives_ros.bringup.cli:main',
            'maze_driver = lfo_primitives_ros.nodes.maze_driver:main',
            'bag_record = lfo_primitives_ros.nodes.bag_record:main',
            'bag_play = lfo_primitives_ros.nodes.bag_play:main',
            'recognize_demonstrations = lfo_primitives_ros.nodes.recognize_demonstrations:main',
            'primitive_recognizer = lfo_primitives_ros.nodes.primitive_recognizer:main',
            'primitive_selector = lfo_primitives_ros.nodes.primitive_selector:main',
            'practice_learner = lfo_primitives_ros.nodes.practice_learner:main',
            'primitive_controller = lfo_primitives_ros.nodes.primitive_controller:main',
            'primitive_controllers = lfo_primitives_ros.nodes.primitive_controller:main_all',
            'game_report = lfo_primitives_ros.nodes.game_report:main',
            'referee = lfo_primitives_ros.nodes.referee:main',
        ],
    },
)
