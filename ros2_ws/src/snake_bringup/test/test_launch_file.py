"""launch/snake.launch.py without launch_ros (not on PyPI): its node actions built against
stand-ins of the launch API, checking the namespace, the remappings and rviz:=true."""

from __future__ import annotations

import importlib.util
import sys
import types
from pathlib import Path

import pytest

LAUNCH = Path(__file__).resolve().parents[1] / 'launch' / 'snake.launch.py'


class _Action:
    def __init__(self, *args, **kw) -> None:
        self.args, self.kw = args, kw


class _Config:
    def __init__(self, name: str) -> None:
        self.name = name

    def perform(self, context) -> str:
        return context[self.name]


@pytest.fixture
def launch_file(monkeypatch):
    stubs = {'launch': ['LaunchDescription'],
             'launch.actions': ['DeclareLaunchArgument', 'EmitEvent', 'OpaqueFunction',
                                'RegisterEventHandler'],
             'launch.event_handlers': ['OnProcessExit'], 'launch.events': ['Shutdown'],
             'launch_ros.actions': ['Node']}
    for mod, names in stubs.items():
        m = types.ModuleType(mod)
        for n in names:
            setattr(m, n, type(n, (_Action,), {}))
        monkeypatch.setitem(sys.modules, mod, m)
    subs = types.ModuleType('launch.substitutions')
    subs.LaunchConfiguration = _Config
    monkeypatch.setitem(sys.modules, 'launch.substitutions', subs)
    monkeypatch.setitem(sys.modules, 'launch_ros', types.ModuleType('launch_ros'))
    spec = importlib.util.spec_from_file_location('snake_launch', LAUNCH)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    monkeypatch.setattr(mod, 'get_package_share_directory', lambda pkg: f'/share/{pkg}')
    return mod


def _actions(mod, **args) -> list:
    return mod._nodes({**mod.ARGS, **args})


def test_root_namespace_no_rviz(launch_file) -> None:
    nodes = [a for a in _actions(launch_file) if type(a).__name__ == 'Node']
    assert sorted(n.kw['name'] for n in nodes) == ['energy_monitor', 'gait', 'simulator', 'torque']
    assert all(n.kw['namespace'] == '' and n.kw['remappings'] == [] for n in nodes)


def test_namespace_remaps_and_rviz(launch_file) -> None:
    acts = _actions(launch_file, namespace='snake1', mode='free_run', rviz='true')
    nodes = {a.kw.get('name', a.kw.get('executable')): a for a in acts
             if type(a).__name__ == 'Node'}
    assert all(n.kw['namespace'] == '/snake1' for k, n in nodes.items() if k != 'rviz2')
    assert nodes['gait'].kw['remappings'] == [('/clock', '/snake1/clock')]  # sim time
    rviz = nodes['rviz2'].kw
    assert rviz['arguments'] == ['-d', '/share/snake_bringup/rviz/snake.rviz']
    remaps = dict(rviz['remappings'])
    assert remaps['/tf'] == '/snake1/tf' and remaps['/robot_description'] == \
        '/snake1/robot_description' and remaps['/sim/markers'] == '/snake1/sim/markers'


def test_a_bad_namespace_is_refused(launch_file) -> None:
    from snake_ros_common.parameters import ParameterError
    with pytest.raises(ParameterError, match="'namespace'"):
        _actions(launch_file, namespace='1bad')
