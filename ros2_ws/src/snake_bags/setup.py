from pathlib import Path

from setuptools import find_packages, setup

package_name = 'snake_bags'
HERE = Path(__file__).resolve().parent


def _share(subdir, patterns):
    """(share/<pkg>/<subdir>, files) for the files matching patterns, globbed at build time."""
    found = {p for pat in patterns for p in HERE.glob(f'{subdir}/{pat}') if p.is_file()}
    files = sorted(str(p.relative_to(HERE)) for p in found)
    return [(f'share/{package_name}/{subdir}', files)] if files else []


setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test', 'test.*']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        *_share('launch', ['*.launch.py', '*.launch.xml', '*.launch.yaml']),
        *_share('config', ['*.yaml', '*.yml', '*.json', '*.toml']),
    ],
    install_requires=['setuptools'],
    zip_safe=False,
    maintainer='Snake Robot Team',
    maintainer_email='snake-robot-team@example.com',
    description=(
        'Recording and reading runs (rosbag2, MCAP) without rclpy: the recorder, '
        'recovery, bag analysis.'),
    license='Apache-2.0',
    extras_require={'test': ['pytest']},
    entry_points={
        'console_scripts': [
        ],
    },
)
