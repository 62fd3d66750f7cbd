"""launch/snake.launch.py without launch_ros (not on PyPI): its node actions built against
stand-ins of the launch API, checking the namespace, the remappings and rviz:=true."""

from __future__ import annotations

import pytest
from _launch_stubs import load_launch_file


@pytest.fixture
def launch_file(monkeypatch):
    mod = load_launch_file(monkeypatch)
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


def test_the_nodes_get_the_run_partition(launch_file, monkeypatch) -> None:
    """dds_guard:=partition (default): every node and RViz read the same new profiles file
    (readable by this user only); dds_guard:=none: none; another value is refused."""
    import os
    import stat
    monkeypatch.delenv('RMW_IMPLEMENTATION', raising=False)
    nodes = [a for a in _actions(launch_file, rviz='true') if type(a).__name__ == 'Node']
    envs = [n.kw['additional_env'] for n in nodes]
    assert len(nodes) == 5 and all(e == envs[0] for e in envs) and envs[0]
    path = envs[0]['FASTRTPS_DEFAULT_PROFILES_FILE']
    assert stat.S_IMODE(os.stat(path).st_mode) == 0o600
    assert 'snake-run-' in open(path).read()
    off = [a for a in _actions(launch_file, dds_guard='none') if type(a).__name__ == 'Node']
    assert all(n.kw['additional_env'] == {} for n in off)
    from snake_ros_common.parameters import ParameterError
    for bad in ('maybe', 'off'):  # the node parameter's check: one line naming it
        with pytest.raises(ParameterError, match="'dds_guard' must be one of 'partition', "
                                                 "'none'"):
            _actions(launch_file, dds_guard=bad)
    monkeypatch.setenv('RMW_IMPLEMENTATION', 'rmw_cyclonedds_cpp')  # reads no profiles
    other = [a for a in _actions(launch_file) if type(a).__name__ == 'Node']
    assert all(n.kw['additional_env'] == {} for n in other)
    assert [n for n in other if n.kw['name'] == 'energy_monitor'][0].kw['parameters'][0][
        'dds_guard'] == 'none'
