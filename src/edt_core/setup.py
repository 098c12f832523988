from setuptools import find_packages, setup

package_name = 'edt_core'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test', 'test.*']),
    include_package_data=False,
    # Paths are relative to the package directory, where colcon runs setup.py.
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='EDT developers',
    maintainer_email='dev@example.com',
    description='The ROS-free core of the EDT workspace: physics (the truth) and the flight software.',
    license='Apache-2.0',
    extras_require={'test': ['pytest']},
)
