"""Run the four-node graph once (pure Python orchestration, no rclpy, no ros2 launch).

    from snake_bringup.launcher import RunSettings, run_graph
    s = run_graph(RunSettings('sidewinding', 1.0, 5.0, 0.1, 0.5), run_dir='runs/x')
    s['speed'], s['efficiency'], s['bag'], s['wall_time']

The installed executables (processes.find_executable: simulator, gait, torque, energy_monitor)
start as subprocesses with ``--ros-args -p ...`` (graph_params.graph_params, checked against
the nodes' tables first) on a private graph: their own ROS_DOMAIN_ID (domains.py) and
ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST; ROS_LOG_DIR defaults to run_dir/logs/ros. They die
with the launcher, whatever kills it (processes.py).

The energy monitor ends the run after ``periods`` gait periods (t_end = periods 2 pi/omega
exactly: the gait shortens the last control step) and writes run_dir/summary.json beside
run_dir/bag; the other nodes then get SIGINT (SIGTERM, SIGKILL after ``stop_timeout``).
A run counts only when it is clean: the summary says ``complete`` and every node exited 0
(the simulator and the torque node exit 3 after refusing conflicting commands). Otherwise the
summary gets ``clean: false`` and ``faults``, and UncleanRunError is raised.
Logs: run_dir/logs/<node>.log; every node writes the number of messages it published per
topic to run_dir/logs/<node>.counts.json on its way out (parameter counts_path), returned as
``published`` = {node: {topic: count}}.

Command line (cli/run_graph.py; scripts/demo.sh):  python -m snake_bringup.launcher
--gait sidewinding
--alpha 1 --omega 5 --env f --run-dir runs/demo [--mode lockstep] [--json]. Exit codes: 0 a
clean run, 1 a run that failed or is not clean, 2 bad input (one line naming the argument and
its range, before anything starts), 130 Ctrl-C, 143 SIGTERM.
"""

from __future__ import annotations

import json
import os
import tempfile
import time
from pathlib import Path

from snake_ros_common.dds_guard import GuardError, run_guard
from snake_ros_common.parameters import ParameterError
from snake_ros_common.run_checks import run_faults

from snake_bringup.domains import domain
from snake_bringup.graph_params import (
    NODES,
    RunSettings,
    check_graph_params,
    check_namespace,
    graph_params,
    node_remaps,
    settings_of,
)
from snake_bringup.processes import command, find_executable, start, stop_processes

__all__ = ['GraphError', 'RunSettings', 'UncleanRunError', 'find_executable', 'graph_params',
           'ros_args', 'run_graph', 'stop_processes']


class GraphError(RuntimeError):
    """The run did not finish: a node died, or the timeout expired. Message has log tails."""


class UncleanRunError(GraphError):
    """The run finished but is not a clean complete run; ``summary`` says why (faults)."""

    def __init__(self, message: str, summary: dict) -> None:
        super().__init__(message)
        self.summary = summary


def _value(v) -> str:
    if isinstance(v, bool):
        return 'true' if v else 'false'
    if isinstance(v, float):
        return repr(v)
    if isinstance(v, (list, tuple)):
        return '[' + ', '.join(_value(x) for x in v) + ']'
    if isinstance(v, str):  # rcl reads the value as YAML: 'off', 'yes', '1e3' unquoted are not
        return "'" + v.replace("'", "''") + "'"  # strings (a bool, a float)
    return str(v)


def ros_args(params: dict, namespace: str = '', remaps=()) -> list[str]:
    """['--ros-args', '-p', 'name:=value', ...] (floats always with a decimal point), then
    the namespace ('-r __ns:=/ns') and remappings ('-r from:=to') where given."""
    out = ['--ros-args']
    for name, value in params.items():
        out += ['-p', f'{name}:={_value(value)}']
    if namespace:
        out += ['-r', f'__ns:={namespace}']
    for old, new in remaps:
        out += ['-r', f'{old}:={new}']
    return out


def _tail(path: Path, lines: int = 15) -> str:
    try:
        return '\n'.join(path.read_text(errors='replace').splitlines()[-lines:])
    except OSError:
        return ''


def new_run_dir(parent: Path = Path('runs')) -> Path:
    """A new, unique run folder runs/<date>-<time>-<random> (two runs in one second differ)."""
    parent.mkdir(parents=True, exist_ok=True)
    return Path(tempfile.mkdtemp(prefix=time.strftime('%Y%m%d-%H%M%S-'), dir=parent))


def run_graph(settings: RunSettings | None = None, *, run_dir: str | Path | None = None,
              domain_id: int | None = None, timeout: float = 180.0, stop_timeout: float = 5.0,
              extra_params: dict[str, dict] | None = None, **fields) -> dict:
    """Run one case through the graph; return the energy monitor's summary.

    ``settings``: the run (graph_params.RunSettings; None: its defaults), keyword ``fields``
    replace some of them (``run_graph(RunSettings(gait='sinus_lifting'), periods=0.5)``, or
    ``run_graph(**case)``). Its ``namespace``: every node in it (topics and services are
    relative: topics.py), so snakes of other namespaces may share the domain ``domain_id``;
    the bag then holds this snake's topics only, under the namespace.

    ``extra_params`` adds or overrides node parameters: {'simulator': {'k_p': 100.0}, ...}.
    Its ``dds_guard``: 'partition' (default) puts the run's readers in a DDS partition of
    their own, so no writer outside the run reaches them (snake_ros_common.dds_guard); 'none'
    leaves DDS as it is (a foreign writer is then delivered, and still makes the run not
    clean). The summary's ``dds_guard`` says which held.
    The returned dict is summary.json plus: run_dir, bag, summary_path, logs (node -> path),
    domain_id, wall_time (launch to summary, s), returncodes (node -> exit code), published
    (node -> {topic: messages published}, from run_dir/logs/<node>.counts.json; {} for a node
    that wrote none), clean (True).
    Raises ParameterError for bad input (before anything starts), GraphError when a node exits
    early or the run exceeds ``timeout`` wall seconds, UncleanRunError when it ended unclean,
    FileNotFoundError when the executables are not built.
    """
    if not (timeout > 0 and stop_timeout > 0):
        raise ParameterError(f"parameter 'timeout' must be in (0, inf) s; got {timeout!r}")
    settings = settings_of(settings, fields)
    params = graph_params(settings, 'bag', 'summary.json')
    check_graph_params(params, settings.periods)
    namespace = check_namespace(settings.namespace)
    try:
        run_dir = (new_run_dir() if run_dir is None else Path(run_dir)).resolve()
        run_dir.mkdir(parents=True, exist_ok=True)
        bag_path, summary_path = run_dir / 'bag', run_dir / 'summary.json'
        log_dir = run_dir / 'logs'
        if bag_path.exists():
            raise ParameterError(f"parameter 'run_dir' must be a new folder: {bag_path} exists")
        log_dir.mkdir(exist_ok=True)
    except OSError as exc:
        raise ParameterError(f"parameter 'run_dir' must be a folder this user can create and "
                             f"write: {exc.filename}: {exc.strerror}") from None
    params = graph_params(settings, bag_path, summary_path)
    counts = {name: log_dir / f'{name}.counts.json' for name, _, _ in NODES}
    for name, path in counts.items():
        params[name]['counts_path'] = str(path)
        path.unlink(missing_ok=True)
    for node, extra in (extra_params or {}).items():
        params[node].update(extra)
    exes = {name: find_executable(pkg, exe) for name, pkg, exe in NODES}

    with domain(domain_id) as dom:
        env = dict(os.environ, ROS_DOMAIN_ID=str(dom), ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST',
                   PYTHONUNBUFFERED='1')
        env.pop('ROS_LOCALHOST_ONLY', None)
        env.setdefault('ROS_LOG_DIR', str(log_dir / 'ros'))  # HOME may be read-only
        try:
            guard, guard_vars = run_guard(settings.dds_guard, namespace, env, log_dir)
        except (GuardError, OSError) as exc:
            raise ParameterError(f"parameter 'dds_guard': {exc}") from None
        env.update(guard_vars)
        params['energy_monitor']['dds_guard'] = guard.partition(':')[0]  # what holds
        procs: dict = {}
        logs = {name: log_dir / f'{name}.log' for name, _, _ in NODES}
        t0 = time.monotonic()
        try:
            for name, _, _ in NODES:
                cmd = [*command(exes[name]), *ros_args(
                    params[name], namespace, node_remaps(namespace, params[name]))]
                (log_dir / f'{name}.cmd').write_text(' '.join(cmd) + '\n')
                with open(logs[name], 'wb') as log:
                    procs[name] = start(cmd, env, log)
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
                   namespace=namespace, dds_guard=guard,
                   returncodes=codes, published={k: _read_counts(v) for k, v in counts.items()})
    faults = run_faults(summary, codes)  # the one definition of a clean run
    summary['clean'] = not faults
    if faults:
        summary['faults'] = faults
    summary_path.write_text(json.dumps(summary) + '\n')
    if faults:
        raise UncleanRunError(f"run not clean: {'; '.join(faults)} (see {log_dir})", summary)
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


if __name__ == '__main__':  # the command line lives in cli/run_graph.py
    from snake_bringup.run_graph import main
    raise SystemExit(main())
