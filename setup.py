"""ament_python build of mr_actuator_ros: the Python package, config/ and the executables."""
from glob import glob

from setuptools import find_packages, setup

PACKAGE = 'mr_actuator_ros'

setup(
    name=PACKAGE,
    version='0.1.0',
    packages=find_packages(exclude=['test', 'test.*']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + PACKAGE]),
        ('share/' + PACKAGE, ['package.xml']),
        ('share/' + PACKAGE + '/config', sorted(glob('config/*.yaml') + glob('config/*.xml'))),
        ('share/' + PACKAGE + '/launch', sorted(glob('launch/*.launch.xml'))),
        ('share/' + PACKAGE + '/urdf', sorted(glob('urdf/*.urdf'))),
        ('share/' + PACKAGE + '/layouts', sorted(glob('layouts/*'))),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='mr_actuator_ros maintainers',
    maintainer_email='maintainers@mr-actuator-ros.org',
    description='Adaptive hysteresis-compensating torque control for MR-clutch robot arms.',
    license='Apache-2.0',
    tests_require=['pytest'],
    entry_points={
        'console_scripts': [
            'mr_arm = mr_actuator_ros.cli:main',
            'arm_sim = mr_actuator_ros.nodes.arm_sim:main',
            'torque_controller = mr_actuator_ros.nodes.torque_controller:main',
            'arm_composed = mr_actuator_ros.nodes.arm_composed:main',
            'torque_reference = mr_actuator_ros.nodes.torque_reference:main',
            'bag_recorder = mr_actuator_ros.nodes.bag_recorder:main',
        ],
    },
)
