"""Helpers of the topic-level tests: private domains, graphs started by hand, an rclpy probe
node inside the test process, bag reading, CPU burners.

Nothing here asserts; the tests do.
"""

from __future__ import annotations

import contextlib
import itertools
import os
import subprocess
import sys
import threading
import time
from collections import defaultdict
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import pytest

CHECK = dict(gait='sidewinding', alpha=1.0, omega=5.0, c_xo=0.1, c_yo=0.5)  # env f


def workspace_built() -> bool:
    try:
        from snake_bringup.launcher import find_executable
        find_executable('snake_sim', 'simulator')
        import rclpy  # noqa: F401
        import snake_msgs.msg  # noqa: F401
    except (ImportError, FileNotFoundError):
        return False
    return True


needs_graph = pytest.mark.skipif(not workspace_built(),
                                 reason='rclpy or the built workspace missing: '
                                        'run scripts/setup.sh and source scripts/env.sh')

NODE_ORDER = ('energy_monitor', 'torque', 'simulator', 'gait')  # launcher's start order
PACKAGES = {'energy_monitor': 'snake_gait_controller', 'torque': 'snake_gait_controller',
            'simulator': 'snake_sim', 'gait': 'snake_gait_controller'}

# ---------------------------------------------------------------- domains

# Ids handed out in sequence (never twice in a session unless more than 99 graphs run), each
# reserved through domain_coordinator's port lock so parallel test runs on the machine (and
# the launcher's own domain_coordinator calls) never get the same id at the same time.
_NEXT = itertools.count(int(os.environ.get('SNAKE_TEST_DOMAIN_START', '20')))


def _selector() -> int:
    return next(_NEXT) % 100 + 1  # 1..100 (domain_coordinator's range)


@contextlib.contextmanager
def reserve_domain() -> Iterator[int]:
    """A ROS_DOMAIN_ID in 1..100 that no other graph on the machine uses while held."""
    from domain_coordinator import domain_id

    with domain_id(selector=_selector) as d:
        yield int(d)


def graph_env(domain: int) -> dict[str, str]:
    env = dict(os.environ, ROS_DOMAIN_ID=str(domain), ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST',
               PYTHONUNBUFFERED='1')
    env.pop('ROS_LOCALHOST_ONLY', None)
    return env


def wait_until(cond: Callable[[], Any], timeout: float, what: str, poll: float = 0.02) -> Any:
    """Poll cond() until it returns something truthy; raise TimeoutError naming ``what``."""
    deadline = time.monotonic() + timeout
    while True:
        got = cond()
        if got:
            return got
        if time.monotonic() > deadline:
            raise TimeoutError(f'timed out after {timeout:g} s waiting for {what}')
        time.sleep(poll)


# ---------------------------------------------------------------- a graph started by hand


class ManualGraph:
    """The four node executables as processes on one domain, each started, signalled and
    restarted by the test (the launcher only runs a graph to its end)."""

    def __init__(self, run_dir: Path, domain: int, params: dict[str, dict]) -> None:
        from snake_bringup.launcher import find_executable
        self.run_dir, self.domain, self.params = Path(run_dir), domain, params
        self.log_dir = self.run_dir / 'logs'
        self.log_dir.mkdir(parents=True, exist_ok=True)
        self.env = graph_env(domain)
        self.exes = {n: find_executable(PACKAGES[n], n) for n in NODE_ORDER}
        self.procs: dict[str, subprocess.Popen] = {}
        self.starts: dict[str, int] = defaultdict(int)

    def command(self, name: str) -> list[str]:
        from snake_bringup.launcher import ros_args
        from snake_bringup.processes import command
        return [*command(self.exes[name]), *ros_args(self.params[name])]

    def log_path(self, name: str) -> Path:
        return self.log_dir / f'{name}.log'

    def log(self, name: str) -> str:
        try:
            return self.log_path(name).read_text(errors='replace')
        except OSError:
            return ''

    def start(self, name: str) -> subprocess.Popen:
        from snake_bringup.processes import start
        self.starts[name] += 1
        with open(self.log_path(name), 'ab') as log:
            log.write(f'=== start {self.starts[name]}: {" ".join(self.command(name))}\n'.encode())
            log.flush()
            p = start(self.command(name), self.env, log)  # dies with the test process
        self.procs[name] = p
        return p

    def start_all(self) -> None:
        for name in NODE_ORDER:
            self.start(name)

    def alive(self, name: str) -> bool:
        p = self.procs.get(name)
        return p is not None and p.poll() is None

    def dead(self) -> list[str]:
        return [n for n, p in self.procs.items() if p.poll() is not None]

    def signal(self, name: str, sig: int) -> None:
        with contextlib.suppress(ProcessLookupError):
            self.procs[name].send_signal(sig)

    def wait(self, name: str, timeout: float) -> int:
        return self.procs[name].wait(timeout)

    def stop(self, timeout: float = 10.0) -> dict[str, int]:
        """SIGINT every live process, then SIGTERM, then SIGKILL; return exit codes."""
        from snake_bringup.launcher import stop_processes
        return stop_processes(self.procs, timeout)

    def tails(self, lines: int = 20) -> str:
        out = []
        for n in self.procs:
            text = '\n'.join(self.log(n).splitlines()[-lines:])
            out.append(f'--- {n} (exit {self.procs[n].poll()}):\n{text}')
        return '\n'.join(out)


def endless_params(run_dir: Path, gait: str = 'sidewinding', alpha: float = 1.0,
                   omega: float = 5.0, c_xo: float = 0.1, c_yo: float = 0.5,
                   bag: bool = True, **extra: dict) -> dict[str, dict]:
    """Node parameters of the launcher for a lockstep run without an end (duration 0)."""
    from snake_bringup.graph_params import RunSettings, graph_params
    run_dir = Path(run_dir)
    params = graph_params(RunSettings(gait, alpha, omega, c_xo, c_yo, periods=1.0),
                          run_dir / 'bag', run_dir / 'summary.json')
    params['gait']['duration'] = 0.0
    params['energy_monitor']['duration'] = 0.0
    if not bag:
        del params['energy_monitor']['bag_path']  # default '': no bag
    for node, values in extra.items():
        params[node].update(values)
    return params


# ---------------------------------------------------------------- probe node


class Probe:
    """An rclpy node in the test process (own context and domain), spun in a thread.

    ``subscribe(topic, type, qos)`` keeps every message received in ``self.msgs[topic]``.
    """

    def __init__(self, domain: int, name: str = 'test_probe') -> None:
        import rclpy
        from rclpy.context import Context
        from rclpy.executors import SingleThreadedExecutor
        from rclpy.signals import SignalHandlerOptions

        os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
        self.context = Context()
        rclpy.init(context=self.context, domain_id=domain,
                   signal_handler_options=SignalHandlerOptions.NO)
        self.node = rclpy.create_node(name, context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.lock = threading.Lock()
        self.msgs: dict[str, list] = defaultdict(list)
        self._stop = False
        self._thread = threading.Thread(target=self._spin, daemon=True)
        self._thread.start()

    def _spin(self) -> None:
        while not self._stop and self.context.ok():
            try:
                self.executor.spin_once(timeout_sec=0.05)
            except Exception:  # the context was shut down under us
                if self._stop:
                    return
                raise

    def subscribe(self, topic: str, msg_type, qos) -> None:
        def cb(msg, topic=topic) -> None:
            with self.lock:
                self.msgs[topic].append(msg)
        self.node.create_subscription(msg_type, topic, cb, qos)

    def get(self, topic: str) -> list:
        with self.lock:
            return list(self.msgs[topic])

    def call(self, srv_type, name: str, request, timeout: float = 30.0):
        client = self.node.create_client(srv_type, name)
        try:
            if not client.wait_for_service(timeout_sec=timeout):
                raise TimeoutError(f'service {name} not available after {timeout:g} s')
            future = client.call_async(request)
            wait_until(future.done, timeout, f'the answer of {name}')
            return future.result()
        finally:
            self.node.destroy_client(client)

    def set_parameters(self, node: str, values: dict, timeout: float = 30.0) -> list:
        from rcl_interfaces.srv import SetParameters
        from rclpy.parameter import Parameter

        req = SetParameters.Request()
        req.parameters = [Parameter(k, value=v).to_parameter_msg() for k, v in values.items()]
        return list(self.call(SetParameters, f'/{node}/set_parameters', req, timeout).results)

    def get_parameters(self, node: str, names: list[str], timeout: float = 30.0) -> list:
        from rcl_interfaces.srv import GetParameters
        from rclpy.parameter import parameter_value_to_python

        req = GetParameters.Request()
        req.names = list(names)
        res = self.call(GetParameters, f'/{node}/get_parameters', req, timeout)
        return [parameter_value_to_python(v) for v in res.values]

    def close(self) -> None:
        import rclpy

        self._stop = True
        self._thread.join(5.0)
        with contextlib.suppress(Exception):
            self.executor.shutdown(timeout_sec=1.0)
        with contextlib.suppress(Exception):
            self.node.destroy_node()
        rclpy.try_shutdown(context=self.context)


# ---------------------------------------------------------------- bags


def stamp_ns(stamp) -> int:
    return int(stamp.sec) * 1_000_000_000 + int(stamp.nanosec)


def sim_param_default(name: str):
    """The simulator's default of parameter ``name``."""
    from snake_sim.simulator_params import simulator_params
    return next(p.default for p in simulator_params() if p.name == name)


def decimated_stamps(stamps: list[int], period: float) -> list[int]:
    """The stamps (ns) of step starts t_0..t_N on which a topic published every ``period``
    sim seconds goes out (state_messages.StatePublisher: at t_0, then at the first t_k at least
    ``period`` after the last one, and at the closing state t_N)."""
    out, next_t = [], 0.0
    for k, ns in enumerate(stamps):
        t = ns * 1e-9
        if period <= 0 or t >= next_t - 1e-9 or k == len(stamps) - 1:
            out.append(ns)
            next_t = t + period
    return out


def read_bag(bag: str | Path) -> tuple[dict[str, list], dict[str, int]]:
    """({topic: [message, ...] in bag order}, {topic: msgcount from the bag's metadata})."""
    from rosbags.highlevel import AnyReader

    msgs: dict[str, list] = defaultdict(list)
    counts: dict[str, int] = defaultdict(int)
    with AnyReader([Path(bag)]) as reader:
        for c in reader.connections:
            counts[c.topic] += int(c.msgcount)
        for c, _t, raw in reader.messages():
            msgs[c.topic].append(reader.deserialize(raw, c.msgtype))
    return dict(msgs), dict(counts)


def expected_mask(yt, end_links: str = 'serpenoid'):
    """The grounding mask of step k from its YawTargets: the criteria at the phase of the
    posture held over the step (its midpoint, YawTargets.phi_hold); the lifting pattern's
    (lifting_patterns) where the message names one other than the paper's (phase 0, 1 window).
    """
    from snake_model.gait.lifting_patterns import LiftingPattern
    from snake_model.gait.rules import serpenoid_mask
    from snake_model.spec import paper_rule
    psi_mid = yt.phase + 0.5 * yt.omega * yt.dt
    n = len(yt.phi) + 1
    if not paper_rule(yt.lift_phase, yt.lift_windows) and yt.gait != 'lateral_undulation':
        pattern = LiftingPattern(yt.k_phi, yt.gait == 'sidewinding', yt.lift_phase,
                                 int(yt.lift_windows))
        return pattern.mask(psi_mid, yt.alpha, yt.t_shape, n, end_links)
    return serpenoid_mask(psi_mid, yt.alpha, yt.t_shape, n, yt.gait, yt.k_phi, end_links)


# ---------------------------------------------------------------- load


@contextlib.contextmanager
def cpu_burners(count: int = 2) -> Iterator[list[subprocess.Popen]]:
    """``count`` processes spinning ``while True: pass``; killed (by their id) on exit."""
    procs: list[subprocess.Popen] = []
    try:
        for _ in range(count):
            procs.append(subprocess.Popen([sys.executable, '-c', 'while True: pass'],
                                          stdin=subprocess.DEVNULL))
        yield procs
    finally:
        for p in procs:
            with contextlib.suppress(ProcessLookupError):
                p.kill()
        for p in procs:
            p.wait()


# ---------------------------------------------------------------- processes of a run


def pids_with(text: str, exclude: tuple[int, ...] = ()) -> list[int]:
    """Processes whose command line contains ``text`` (a run folder: every node's arguments
    name it), this process and ``exclude`` left out."""
    out = []
    for entry in Path('/proc').iterdir():
        if not entry.name.isdigit() or int(entry.name) in (os.getpid(), *exclude):
            continue
        try:
            cmdline = (entry / 'cmdline').read_bytes().replace(b'\0', b' ').decode(
                errors='replace')
        except OSError:
            continue
        if text in cmdline:
            out.append(int(entry.name))
    return out


def launcher(args: list[str], env: dict | None = None, **kw) -> subprocess.Popen:
    """python -m snake_bringup.launcher ARGS, output captured."""
    return subprocess.Popen([sys.executable, '-m', 'snake_bringup.launcher', *args],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            stdin=subprocess.DEVNULL, env=env, **kw)
