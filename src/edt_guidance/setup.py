import os
from glob import glob

from setuptools import find_packages, setup

package_name = 'edt_guidance'

data_files = [
    ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
    ('share/' + package_name, ['package.xml']),
]
# Paths are relative to the package directory, where colcon runs setup.py.
for sub, pattern in (('config', '*.yaml'),):
    if os.path.isdir(sub):
        data_files.append(
            ('share/' + package_name + '/' + sub, sorted(glob(os.path.join(sub, pattern)))))

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test', 'test.*']),
    include_package_data=False,
    data_files=data_files,
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='EDT developers',
    maintainer_email='dev@example.com',
    description='Guidance and tether-current controller nodes (EDT orbit transfer).',
    license='Apache-2.0',
    extras_require={'test': ['pytest']},
    entry_points={
        'console_scripts': [
            'guidance = edt_guidance.guidance_node:main',
            'current_controller = edt_guidance.controller_node:main',
        ],
    },
)
