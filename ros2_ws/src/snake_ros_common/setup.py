from setuptools import find_packages, setup

package_name = 'snake_ros_common'


setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test', 'test.*']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
    ],
    install_requires=['setuptools'],
    zip_safe=False,
    maintainer='Snake Robot Team',
    maintainer_email='snake-robot-team@example.com',
    description=(
        'Node plumbing shared by every node of the suite: parameter tables, node runner, '
        'QoS, discovery, message fields, command checks.'),
    license='Apache-2.0',
    extras_require={'test': ['pytest']},
)
