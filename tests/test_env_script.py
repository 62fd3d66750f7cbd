"""scripts/env.sh from a clone path with spaces, and its loud failure."""

from __future__ import annotations

import os
import shutil
import subprocess
from pathlib import Path

import pytest
from _graph_tools import needs_graph

ROOT = Path(__file__).resolve().parents[1]
pytestmark = [needs_graph]


def _source(root: Path, then: str) -> subprocess.CompletedProcess:
    env = {k: v for k, v in os.environ.items() if k not in (  # a fresh shell
        'PYTHONPATH', 'AMENT_PREFIX_PATH', 'CMAKE_PREFIX_PATH', 'LD_LIBRARY_PATH',
        'COLCON_PREFIX_PATH', 'VIRTUAL_ENV') and not k.startswith('_ROS_WHEELS_BOOTSTRAP')}
    script = f'source "{root}/scripts/env.sh" || exit 7\n{then}'
    return subprocess.run(['bash', '-c', script], env=env, capture_output=True, text=True,
                          timeout=120)


@pytest.fixture
def spaced_clone(tmp_path) -> Path:
    """The scripts and the built workspace under a path with spaces (the venv linked)."""
    root = tmp_path / 'a clone' / 'with spaces'
    (root / 'ros2_ws').mkdir(parents=True)
    shutil.copytree(ROOT / 'scripts', root / 'scripts')
    shutil.copytree(ROOT / 'ros2_ws' / 'install', root / 'ros2_ws' / 'install', symlinks=True)
    (root / '.venv').symlink_to(ROOT / '.venv')
    return root


def test_env_sh_works_from_a_path_with_spaces(spaced_clone) -> None:
    r = _source(spaced_clone, '''python - <<'PY'
import snake_bringup.launcher, snake_msgs.msg, snake_ros_common.commands as c
print(c.__file__)
from snake_bringup.processes import command, find_executable
import subprocess
exe = find_executable('snake_sim', 'simulator')
print(exe)
rc = subprocess.run([*command(exe), '--ros-args', '-p', 'links:=3']).returncode
print('rc', rc)
PY''')
    assert r.returncode == 0, r.stderr
    lines = r.stdout.splitlines()
    assert lines[0].startswith(str(spaced_clone / 'ros2_ws' / 'install')), lines
    assert lines[1].startswith(str(spaced_clone)), lines
    assert lines[2] == 'rc 2', (lines, r.stderr)  # the node ran, and refused links=3
    assert "parameter 'links' must be" in r.stderr


def test_env_sh_fails_loudly(spaced_clone) -> None:
    dsv = spaced_clone / 'ros2_ws/install/snake_sim/share/snake_sim/hook/pythonpath.dsv'
    dsv.write_text('bogus;PYTHONPATH;lib\n')
    r = _source(spaced_clone, 'echo sourced')
    assert r.returncode == 7 and 'sourced' not in r.stdout
    assert 'env.sh:' in r.stderr and 'bogus' in r.stderr
    shutil.rmtree(spaced_clone / 'ros2_ws/install/snake_sim')
    r = _source(spaced_clone, 'echo sourced')
    assert r.returncode == 7 and 'snake_sim is not built' in r.stderr
