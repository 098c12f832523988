import os
from glob import glob

from setuptools import find_packages, setup

package_name = 'edt_tools'

data_files = [
    ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
    ('share/' + package_name, ['package.xml']),
]
# Paths are relative to the package directory, where colcon runs setup.py.
# config/fastdds_profile.xml: the Fast DDS profile of the graph's nodes (edt_tools/graph/processes.py).
for sub, patterns in (('config', ('*.yaml', '*.xml')), ('launch', ('*.py',))):
    if os.path.isdir(sub):
        files = sorted(f for pattern in patterns for f in glob(os.path.join(sub, pattern)))
        data_files.append(('share/' + package_name + '/' + sub, files))

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test', 'test.*']),
    package_data={package_name + '.inputs': ['scenarios/*.yaml']},
    include_package_data=False,
    data_files=data_files,
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='EDT developers',
    maintainer_email='dev@example.com',
    description='Scenario, recording and analysis tools (EDT orbit transfer).',
    license='Apache-2.0',
    extras_require={'test': ['pytest']},
    entry_points={
        'console_scripts': [
            'recorder = edt_tools.graph.recorder_node:main',
            'composed = edt_tools.graph.composed:main',
            'send_goal = edt_tools.graph.send_goal:main',
            'report = edt_tools.cli.report_command:main',
            'lifecycle_manager = edt_tools.graph.lifecycle_manager:main',
        ],
    },
)
