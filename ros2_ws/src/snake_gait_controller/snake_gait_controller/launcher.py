"""Run the four-node graph once (pure Python orchestration, no rclpy, no ros2 launch).

    from snake_gait_controller.launcher import run_graph
    s = run_graph('sidewinding', 1.0, 5.0, 0.1, 0.5, run_dir='runs/x')
    s['speed'], s['efficiency'], s['bag'], s['wall_time']

The installed executables (``<prefix>/lib/<pkg>/<exe>`` of the AMENT_PREFIX_PATH entries:
simulator, gait, torque, energy_monitor) start as subprocesses with ``--ros-args -p ...`` on a
private graph: their own ROS_DOMAIN_ID and ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST.

Domain id: ``domain_id`` when given; otherwise one in 40-99 (DOMAIN_RANGE) that is free:
reserved through domain_coordinator when importable (asked for ids in that range only: its
default hands out 1, 2, ... which tools and other test graphs use; an id it returns outside the
range is not kept), and whose RTPS discovery port is not bound on this machine.

The energy monitor ends the run after ``periods`` gait periods (t_end = periods 2 pi/omega
exactly: the gait shortens the last control step) and writes run_dir/summary.json beside
run_dir/bag; the other nodes then get SIGINT (SIGTERM, SIGKILL after ``stop_timeout``).
Logs: run_dir/logs/<node>.log; every node writes the number of messages it published per
topic to run_dir/logs/<node>.counts.json on its way out (parameter counts_path), returned as
``published`` = {node: {topic: count}}.

Command line (scripts/demo.sh):  python -m snake_gait_controller.launcher --gait sidewinding
--alpha 1 --omega 5 --env f --run-dir runs/demo [--mode lockstep] [--json]
"""

from __future__ import annotations

import argparse
import contextlib
import json
import math
import os
import random
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

NODES = (  # (name, package, executable); started in this order
    ('energy_monitor', 'snake_gait_controller', 'energy_monitor'),
    ('torque', 'snake_gait_controller', 'torque'),
    ('simulator', 'snake_sim', 'simulator'),
    ('gait', 'snake_gait_controller', 'gait'),
)


class GraphError(RuntimeError):
    """The run did not finish: a node died, or the timeout expired. Message has log tails."""


def find_executable(package: str, exe: str) -> Path:
    """<prefix>/lib/<package>/<exe> of the first AMENT_PREFIX_PATH entry that has it."""
    for prefix in os.environ.get('AMENT_PREFIX_PATH', '').split(os.pathsep):
        if prefix:
            path = Path(prefix) / 'lib' / package / exe
            if path.is_file() and os.access(path, os.X_OK):
                return path
    raise FileNotFoundError(f'{package}/{exe} not found under AMENT_PREFIX_PATH: '
                            'run scripts/setup.sh and source scripts/env.sh')


def _value(v) -> str:
    if isinstance(v, bool):
        return 'true' if v else 'false'
    if isinstance(v, float):
        return repr(v)
    if isinstance(v, (list, tuple)):
        return '[' + ', '.join(_value(x) for x in v) + ']'
    return str(v)


def ros_args(params: dict) -> list[str]:
    """['--ros-args', '-p', 'name:=value', ...] (floats always with a decimal point)."""
    out = ['--ros-args']
    for name, value in params.items():
        out += ['-p', f'{name}:={_value(value)}']
    return out


DOMAIN_RANGE = range(40, 100)  # ROS_DOMAIN_IDs the launcher picks from


def _dds_port_free(d: int) -> bool:
    """True when the unicast discovery port of participant 0 of domain d is not bound."""
    port = 7400 + 250 * d + 10  # RTPS: PB + DG * d + d1
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        try:
            s.bind(('', port))
        except OSError:
            return False
    return True


def _candidate_ids() -> list[int]:
    ids = list(DOMAIN_RANGE)
    random.shuffle(ids)
    return ids


def _free_domain_id() -> int:
    """A ROS_DOMAIN_ID in 40-99 whose discovery port is free on this machine."""
    for d in _candidate_ids():
        if _dds_port_free(d):
            return d
    return random.choice(DOMAIN_RANGE)


class _RangeSelector:
    """domain_coordinator selector: ids of DOMAIN_RANGE in random order, DDS-free ones first."""

    def __init__(self) -> None:
        ids = _candidate_ids()
        free = [d for d in ids if _dds_port_free(d)]
        self._ids = free + [d for d in ids if d not in free]
        self._i = 0

    def __call__(self) -> int:
        d = self._ids[self._i % len(self._ids)]
        self._i += 1
        return d


@contextlib.contextmanager
def _domain(domain_id: int | None):
    """The domain id of one run (see the module docstring), reserved while the run lasts."""
    if domain_id is not None:
        yield int(domain_id)
        return
    try:
        from domain_coordinator import domain_id as coordinated
    except ImportError:
        yield _free_domain_id()
        return
    # domain_coordinator's context manager swallows an OSError raised inside it and then
    # fails; keep the run's own errors out of it and raise them after it closed.
    error = None
    with coordinated(_RangeSelector()) as d:
        d = int(d)
        try:
            yield d if d in DOMAIN_RANGE else _free_domain_id()
        except BaseException as exc:  # noqa: BLE001 - re-raised below, unchanged
            error = exc
    if error is not None:
        raise error


def graph_params(gait: str, alpha: float, omega: float, c_xo: float, c_yo: float, T: float,
                 links: int, periods: float, control_period: float, mode: str,
                 bag_path: Path, summary_path: Path, storage: str) -> dict[str, dict]:
    """Parameters of each node for one run."""
    duration = periods * 2.0 * math.pi / omega
    common = {'links': int(links), 'control_period': float(control_period), 'mode': mode}
    return {
        'simulator': {**common, 'c_xo': float(c_xo), 'c_yo': float(c_yo),
                      'wait_for': 'energy_monitor'},
        # sim time only where a node reads its clock: the free-run gait (a sim-time timer) and
        # the energy monitor (which records /clock anyway). In lockstep the gait is paced by
        # /sim/normal_forces and the torque node never reads a clock: every /clock subscriber
        # is one more delivery (and wake-up) per integration sub-step on the simulator's path.
        'gait': {**common, 'use_sim_time': mode == 'free_run',
                 'wait_for': 'simulator,torque,energy_monitor',
                 'gait': gait, 'alpha': float(alpha),
                 'omega': float(omega), 'T': float(T), 'duration': duration},
        'torque': {'links': int(links), 'use_sim_time': False},
        'energy_monitor': {'links': int(links), 'use_sim_time': True,
                           'bag_path': str(bag_path), 'storage': storage,
                           'duration': duration, 'summary_path': str(summary_path)},
    }


def _tail(path: Path, lines: int = 15) -> str:
    try:
        return '\n'.join(path.read_text(errors='replace').splitlines()[-lines:])
    except OSError:
        return ''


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


def run_graph(gait: str, alpha: float, omega: float, c_xo: float, c_yo: float, T: float = 2.0,
              links: int = 16, periods: float = 2.1, control_period: float = 0.01,
              mode: str = 'lockstep', run_dir: str | Path | None = None,
              domain_id: int | None = None, storage: str = 'mcap', timeout: float = 180.0,
              stop_timeout: float = 5.0, extra_params: dict[str, dict] | None = None) -> dict:
    """Run one case through the graph; return the energy monitor's summary.

    ``extra_params`` adds or overrides node parameters: {'simulator': {'k_p': 100.0}, ...}.
    The returned dict is summary.json plus: run_dir, bag, summary_path, logs (node -> path),
    domain_id, wall_time (launch to summary, s), returncodes (node -> exit code), published
    (node -> {topic: messages published}, from run_dir/logs/<node>.counts.json; {} for a node
    that wrote none).
    Raises GraphError when a node exits early or the run exceeds ``timeout`` wall seconds,
    FileNotFoundError when the executables are not built.
    """
    if run_dir is None:
        run_dir = Path('runs') / time.strftime('%Y%m%d-%H%M%S')
    run_dir = Path(run_dir).resolve()
    run_dir.mkdir(parents=True, exist_ok=True)
    bag_path, summary_path, log_dir = run_dir / 'bag', run_dir / 'summary.json', run_dir / 'logs'
    if bag_path.exists():
        raise FileExistsError(f'{bag_path} exists: give a new run_dir')
    log_dir.mkdir(exist_ok=True)
    params = graph_params(gait, alpha, omega, c_xo, c_yo, T, links, periods, control_period,
                          mode, bag_path, summary_path, storage)
    counts = {name: log_dir / f'{name}.counts.json' for name, _, _ in NODES}
    for name, path in counts.items():
        params[name]['counts_path'] = str(path)
        path.unlink(missing_ok=True)
    for node, extra in (extra_params or {}).items():
        params[node].update(extra)
    exes = {name: find_executable(pkg, exe) for name, pkg, exe in NODES}

    with _domain(domain_id) as dom:
        env = dict(os.environ, ROS_DOMAIN_ID=str(dom), ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST',
                   PYTHONUNBUFFERED='1')
        env.pop('ROS_LOCALHOST_ONLY', None)
        procs: dict[str, subprocess.Popen] = {}
        logs = {name: log_dir / f'{name}.log' for name, _, _ in NODES}
        t0 = time.monotonic()
        try:
            for name, _, _ in NODES:
                cmd = [str(exes[name]), *ros_args(params[name])]
                (log_dir / f'{name}.cmd').write_text(' '.join(cmd) + '\n')
                with open(logs[name], 'wb') as log:
                    procs[name] = subprocess.Popen(cmd, env=env, stdout=log,
                                                   stderr=subprocess.STDOUT,
                                                   stdin=subprocess.DEVNULL)
            monitor = procs['energy_monitor']
            deadline = t0 + timeout
            while monitor.poll() is None:
                dead = [n for n, p in procs.items() if n != 'energy_monitor'
                        and p.poll() is not None]
                if dead:
                    raise GraphError(_failure(f'{", ".join(dead)} exited early', dead, procs,
                                              logs))
                if time.monotonic() > deadline:
                    raise GraphError(_failure(f'timeout after {timeout:g} s', list(procs),
                                              procs, logs))
                time.sleep(0.01)
            wall = time.monotonic() - t0
            if monitor.returncode != 0 or not summary_path.is_file():
                raise GraphError(_failure(f'energy_monitor exit {monitor.returncode}',
                                          ['energy_monitor'], procs, logs))
        finally:
            codes = stop_processes(procs, stop_timeout)
    summary = json.loads(summary_path.read_text())
    summary.update(run_dir=str(run_dir), bag=str(bag_path), summary_path=str(summary_path),
                   logs={k: str(v) for k, v in logs.items()}, domain_id=dom, wall_time=wall,
                   returncodes=codes, published={k: _read_counts(v) for k, v in counts.items()})
    summary_path.write_text(json.dumps(summary) + '\n')
    return summary


def _read_counts(path: Path) -> dict[str, int]:
    try:
        return json.loads(path.read_text())
    except (OSError, ValueError):
        return {}


def _failure(what: str, names: list[str], procs: dict, logs: dict) -> str:
    parts = [what]
    for n in names:
        p = procs.get(n)
        rc = p.poll() if p is not None else None
        parts.append(f'--- {n} (exit {rc}) {logs[n]}:\n{_tail(logs[n])}')
    return '\n'.join(parts)


def main(argv: list[str] | None = None) -> int:
    from snake_sim.environments import ENVIRONMENTS

    ap = argparse.ArgumentParser(prog='python -m snake_gait_controller.launcher',
                                 description='Run one case through the ROS 2 graph.')
    ap.add_argument('--gait', default='sidewinding')
    ap.add_argument('--alpha', type=float, default=1.0)
    ap.add_argument('--omega', type=float, default=5.0)
    ap.add_argument('--env', choices=sorted(ENVIRONMENTS), default=None,
                    help='friction preset (default f unless --c-xo/--c-yo)')
    ap.add_argument('--c-xo', type=float, default=None)
    ap.add_argument('--c-yo', type=float, default=None)
    ap.add_argument('--T', type=float, default=2.0)
    ap.add_argument('--links', type=int, default=16)
    ap.add_argument('--periods', type=float, default=2.1)
    ap.add_argument('--control-period', type=float, default=0.01)
    ap.add_argument('--mode', choices=('lockstep', 'free_run'), default='lockstep')
    ap.add_argument('--storage', choices=('mcap', 'sqlite3'), default='mcap')
    ap.add_argument('--run-dir', default=None)
    ap.add_argument('--domain-id', type=int, default=None)
    ap.add_argument('--timeout', type=float, default=180.0)
    ap.add_argument('--json', action='store_true', help='print the summary as one JSON line')
    a = ap.parse_args(argv)
    if a.c_xo is not None or a.c_yo is not None:
        if a.c_xo is None or a.c_yo is None:
            ap.error('give both --c-xo and --c-yo')
        c_xo, c_yo = a.c_xo, a.c_yo
    else:
        c_xo, c_yo = ENVIRONMENTS[a.env or 'f']
    try:
        s = run_graph(a.gait, a.alpha, a.omega, c_xo, c_yo, T=a.T, links=a.links,
                      periods=a.periods, control_period=a.control_period, mode=a.mode,
                      run_dir=a.run_dir, domain_id=a.domain_id, storage=a.storage,
                      timeout=a.timeout)
    except (GraphError, FileNotFoundError, FileExistsError) as exc:
        sys.stderr.write(f'launcher: error: {exc}\n')
        return 1
    if a.json:
        print(json.dumps(s))
    else:
        print(f"speed {s['speed']:.6g} m/s  efficiency {s['efficiency']:.6g} m/J  "
              f"E_yaw {s['E_yaw']:.6g} J  E_pitch {s['E_pitch']:.6g} J  "
              f"wall {s['wall_time']:.2f} s\nrun folder: {s['run_dir']}")
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
