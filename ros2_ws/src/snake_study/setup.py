from setuptools import find_packages, setup

package_name = 'snake_study'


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
        'The study without ROS: sweeps, Pareto fronts, optimisation, reports, figures and '
        'the command-line tools.'),
    license='Apache-2.0',
    extras_require={'test': ['pytest']},
)
