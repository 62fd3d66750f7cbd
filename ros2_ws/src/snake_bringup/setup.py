from pathlib import Path

from setuptools import find_packages, setup

package_name = 'snake_bringup'
HERE = Path(__file__).resolve().parent
# The executables import their entry point directly; the default script first looks it up in
# the installed metadata, ~60 ms of every start.
FAST_ENTRY_SCRIPT = """# EASY-INSTALL-ENTRY-SCRIPT: %(spec)r,%(group)r,%(name)r
import sys
from importlib import import_module

if __name__ == '__main__':
    _module, _, _func = '%(ep)s'.split('=', 1)[1].strip().partition(':')
    sys.exit(getattr(import_module(_module), _func)())
"""
try:
    from setuptools.command.easy_install import ScriptWriter
    ScriptWriter.template = FAST_ENTRY_SCRIPT
except ImportError:  # a setuptools without easy_install writes its own scripts
    pass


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
        *_share('rviz', ['*.rviz']),
        *_share('foxglove', ['*.json']),
    ],
    install_requires=['setuptools'],
    zip_safe=False,
    maintainer='Snake Robot Team',
    maintainer_email='snake-robot-team@example.com',
    description=(
        'One run of the snake graph: its parameters, node processes, private domains, the '
        'launcher and the launch file.'),
    license='Apache-2.0',
    extras_require={'test': ['pytest']},
    entry_points={
        'console_scripts': [
            'run_graph = snake_bringup.launcher:main',
        ],
    },
)
