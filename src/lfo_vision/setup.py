from setuptools import find_packages, setup

package_name = 'lfo_vision'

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
    description='60 Hz colour-blob vision: camera, calibration, tracking.',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'blob_tracker = lfo_vision.nodes.blob_tracker:main',
            'camera = lfo_vision.nodes.camera:main',
            'vision_setup = lfo_vision.nodes.vision_setup:main',
        ],
    },
)
