from setuptools import find_packages, setup

package_name = 'lfo_sim_bridge'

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
    description='Simulated cells standing in for the hardware.',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'sim_clock = lfo_sim_bridge.nodes.sim_clock:main',
            'maze_sim = lfo_sim_bridge.nodes.maze_sim:main',
            'hockey_sim = lfo_sim_bridge.nodes.hockey_sim:main',
            'maze_experiment = lfo_sim_bridge.maze.experiment:main',
            'hockey_experiment = lfo_sim_bridge.hockey.experiment:main',
            'maze_practice = lfo_sim_bridge.maze.practice_experiment:main',
            'hockey_practice = lfo_sim_bridge.hockey.practice_experiment:main',
            'maze_referee_agreement = lfo_sim_bridge.maze.referee_agreement:main',
        ],
    },
)
