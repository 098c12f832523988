import os
from glob import glob

from setuptools import setup

package_name = 'edt_bringup'

# Paths are relative to the package directory, where colcon runs setup.py.
setup(
    name=package_name,
    version='0.1.0',
    packages=[],
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        ('share/' + package_name + '/launch', sorted(glob(os.path.join('launch', '*.py')))),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='EDT developers',
    maintainer_email='dev@example.com',
    description='Bring-up of the EDT orbit-transfer graph: the launch file.',
    license='Apache-2.0',
)
