"""Node processes of a graph: found under AMENT_PREFIX_PATH, started so that they never outlive
the process that started them, and stopped in order (SIGINT, SIGTERM, SIGKILL).

Each child asks the kernel (Linux prctl PR_SET_PDEATHSIG) for SIGTERM when its parent dies,
whatever kills the parent, SIGKILL included; a node takes SIGTERM like Ctrl-C (the energy
monitor closes its bag). Each child also gets a process group of its own, so a Ctrl-C at the
terminal reaches the launcher only, which then stops the nodes in order.
"""

from __future__ import annotations

import contextlib
import ctypes
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

PR_SET_PDEATHSIG = 1


def find_executable(package: str, exe: str) -> Path:
    """<prefix>/lib/<package>/<exe> of the first AMENT_PREFIX_PATH entry that has it."""
    for prefix in os.environ.get('AMENT_PREFIX_PATH', '').split(os.pathsep):
        if prefix:
            path = Path(prefix) / 'lib' / package / exe
            if path.is_file() and os.access(path, os.X_OK):
                return path
    raise FileNotFoundError(f'{package}/{exe} not found under AMENT_PREFIX_PATH: '
                            'run scripts/setup.sh and source scripts/env.sh')


def command(exe: Path) -> list[str]:
    """The argv that runs ``exe``: a Python console script runs under this interpreter (its
    shebang cannot name a path with spaces), anything else as it is."""
    with open(exe, 'rb') as f:
        first = f.readline(200)
    if first.startswith(b'#!') and b'python' in first:
        return [sys.executable, str(exe)]
    return [str(exe)]


def _die_with_parent(parent: int) -> None:
    """preexec_fn: SIGTERM when the parent dies; own process group."""
    os.setpgid(0, 0)
    if sys.platform.startswith('linux'):
        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(PR_SET_PDEATHSIG, signal.SIGTERM, 0, 0, 0)
    if os.getppid() != parent:  # the parent died before prctl took effect
        os._exit(1)


def start(cmd: list[str], env: dict, log) -> subprocess.Popen:
    """Start cmd with stdout and stderr into the open file ``log``; it dies with us."""
    parent = os.getpid()
    return subprocess.Popen(cmd, env=env, stdout=log, stderr=subprocess.STDOUT,
                            stdin=subprocess.DEVNULL,
                            preexec_fn=lambda: _die_with_parent(parent))  # noqa: PLW1509


def stop_processes(procs: dict, timeout: float) -> dict[str, int]:
    """SIGINT every live process, then SIGTERM, then SIGKILL; return exit codes."""
    for sig in (signal.SIGINT, signal.SIGTERM, signal.SIGKILL):
        live = [p for p in procs.values() if p.poll() is None]
        if not live:
            break
        for p in live:
            with contextlib.suppress(ProcessLookupError):
                p.send_signal(sig)
        deadline = time.monotonic() + timeout
        for p in live:
            with contextlib.suppress(subprocess.TimeoutExpired):
                p.wait(max(0.0, deadline - time.monotonic()))
    return {name: p.wait() for name, p in procs.items()}
