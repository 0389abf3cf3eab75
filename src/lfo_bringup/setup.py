from glob import glob

from setuptools import find_packages, setup

package_name = 'lfo_bringup'

# config/ is a link to the workspace's top-level config/, so that cell descriptions, parameter
# files, layouts and the DDS profile have one home and are installed where `cell`, launch files
# and `ros2 run ... --params-file` find them. The `lfo_config` resource tells nodes of the other
# packages where it is (lfo_msgs_py.config), without them depending on this package.
setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/ament_index/resource_index/lfo_config', ['resource/lfo_config/' + package_name]),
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
    description='Cell bring-up: cell descriptions, the cell supervisor, launch files and the installed config.',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'cell = lfo_bringup.cli:main',
        ],
    },
)
