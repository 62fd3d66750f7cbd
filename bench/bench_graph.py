"""ROS graph benchmark: the check case (sidewinding, alpha 1.0, omega 5 rad/s, env f; 16 links,
10 ms control period) through the lockstep four-node graph (launcher.run_graph) and through the
offline engine (simulate), ``--repeats`` runs each (default 3); every figure is the median over
the repeats.

Printed: wall times (whole run and stepping), the real-time factor (t_end / stepping wall time)
against its target 10, the graph's overhead per control step, (graph stepping time - offline
time) / steps, against its target 0.5 ms, both beside the issue's earlier figures (0.87 ms,
RTF 5.6) as ratios; the CPU time of each node per control step, the messages per step, and the
floor of the messaging: a two-process rclpy ping-pong (bench/_pingpong.py) measured in the same
call, its CPU per message times the deliveries per step.

Run: `make bench` (or `python bench/bench_graph.py [--repeats N]` after
`source scripts/env.sh`).
"""

from __future__ import annotations

import argparse
import json
import os
import re
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from snake_bringup.domains import domain
from snake_bringup.launcher import run_graph
from snake_model.engine.simulation import Case, simulate

CHECK = dict(gait='sidewinding', alpha=1.0, omega=5.0, c_xo=0.1, c_yo=0.5)  # env f
TARGET_OVERHEAD, TARGET_RTF = 0.5e-3, 10.0  # s per control step; t_end / stepping time
EARLIER_OVERHEAD, EARLIER_RTF = 0.87e-3, 5.6  # the figures of an earlier session
NODES = ('simulator', 'gait', 'torque', 'energy_monitor')
SUBSCRIBERS = {  # topic -> subscriptions in the lockstep graph (the monitor records every one)
    '/clock': 1, '/sim/joint_states': 1, '/sim/normal_forces': 2, '/sim/base_odom': 1,
    '/sim/cm_odom': 1, '/sim/markers': 1, '/sim/status': 1, '/gait/yaw_targets': 3,
    '/gait/grounding_mask': 2, '/torque/pitch_torques': 2, '/energy/state': 0,
    '/joint_states': 1, '/tf': 1, '/tf_static': 1, '/robot_description': 1}
CORES = os.cpu_count() or 1


def node_cpu(log_dir: Path, steps: int, main_thread: bool = False) -> dict[str, float]:
    """CPU seconds per control step each node spent spinning (its exit line), all threads
    (``main_thread``: the Python main thread alone)."""
    out = {}
    for name in NODES:
        m = re.search(r'exit \d+: cpu [\d.]+ s, ([\d.]+) s spinning(?: \(([\d.]+) s in the main)?',
                      (log_dir / f'{name}.log').read_text(errors='replace'))
        value = m and m.group(2 if main_thread else 1)
        out[name] = float(value) / steps if value else float('nan')
    return out


def graph_once(run_dir: Path) -> dict:
    t0 = time.perf_counter()
    s = run_graph(**CHECK, links=16, control_period=0.01, mode='lockstep', run_dir=run_dir,
                  timeout=600)
    total = time.perf_counter() - t0  # start of the processes to all of them stopped
    if not s.get('complete') or s.get('fallback_steps'):
        raise RuntimeError(f'graph run incomplete or with fallback steps: {s["run_dir"]}')
    published: dict[str, int] = {}
    for counts in s['published'].values():
        for topic, n in counts.items():
            published[topic] = published.get(topic, 0) + n
    return {'total': total, 'launch_to_summary': s['wall_time'],
            'stepping': s['wall_time_steps'], 'steps': s['steps'], 't_end': s['t_end'],
            'cpu': node_cpu(run_dir / 'logs', s['steps']),
            'cpu_main': node_cpu(run_dir / 'logs', s['steps'], main_thread=True),
            'published': published}


def offline_once() -> dict:
    t0 = time.perf_counter()
    r = simulate(Case(**CHECK))
    return {'wall': time.perf_counter() - t0, 'steps': r.steps}


def ping_pong(n: int = 2000) -> dict:
    """Round trip and CPU per round trip of bench/_pingpong.py on a private domain."""
    script = str(Path(__file__).with_name('_pingpong.py'))
    with domain(None) as dom:
        env = dict(os.environ, ROS_DOMAIN_ID=str(dom), ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST')
        echo = subprocess.Popen([sys.executable, script, 'echo', str(n)], env=env,
                                stdout=subprocess.PIPE, text=True)
        ping = subprocess.run([sys.executable, script, 'ping', str(n)], env=env,
                              capture_output=True, text=True, timeout=120)
        out_echo, _ = echo.communicate(timeout=120)
    res = json.loads(ping.stdout.strip().splitlines()[-1])
    res.update(json.loads(out_echo.strip().splitlines()[-1]))
    return res


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--repeats', type=int, default=3)
    a = ap.parse_args(argv)
    os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')

    offline_once()  # warm-up: imports, caches
    offline = [offline_once() for _ in range(a.repeats)]
    graph = []
    with tempfile.TemporaryDirectory(prefix='bench_graph_') as tmp:
        for i in range(a.repeats):
            graph.append(graph_once(Path(tmp) / f'run{i}'))
    pp = ping_pong()

    med = statistics.median
    off_wall = med(r['wall'] for r in offline)
    g_total = med(r['total'] for r in graph)
    g_launch = med(r['launch_to_summary'] for r in graph)
    g_step = med(r['stepping'] for r in graph)
    steps, t_end = graph[0]['steps'], graph[0]['t_end']
    overhead = med((r['stepping'] - off_wall) / r['steps'] for r in graph)
    rtf = med(r['t_end'] / r['stepping'] for r in graph)

    print(f'check case: sidewinding alpha=1.0 omega=5 env f, 16 links, dt = 10 ms, '
          f't_end = {t_end:.6f} s, {steps} control steps (median of {a.repeats})')
    print(f'  {"":34}{"graph":>12}{"offline":>12}')
    print(f'  {"whole run wall time [s]":34}{g_total:12.3f}{off_wall:12.3f}'
          f'   (graph: processes started to stopped; launch to summary {g_launch:.3f} s)')
    print(f'  {"stepping wall time [s]":34}{g_step:12.3f}{off_wall:12.3f}'
          f'   (graph: first to last joint-state sample)')
    print(f'  {"real-time factor (t_end/stepping)":34}{rtf:12.2f}{t_end / off_wall:12.2f}')
    print(f'  {"control steps per second":34}{steps / g_step:12.1f}{steps / off_wall:12.1f}'
          f'   (offline: {offline[0]["steps"]} RK4 steps over the same t_end)')
    print(f'  graph overhead per control step: {overhead * 1e3:.3f} ms (target '
          f'{TARGET_OVERHEAD * 1e3:.1f} ms: ratio {overhead / TARGET_OVERHEAD:.2f}; earlier '
          f'{EARLIER_OVERHEAD * 1e3:.2f} ms: ratio {overhead / EARLIER_OVERHEAD:.2f})')
    print(f'  real-time factor: {rtf:.2f} (target {TARGET_RTF:.0f}: ratio {rtf / TARGET_RTF:.2f}; '
          f'earlier {EARLIER_RTF}: ratio {rtf / EARLIER_RTF:.2f})')
    print('  graph runs: ' + ', '.join(f'{r["stepping"]:.3f}' for r in graph)
          + ' s stepping; offline: ' + ', '.join(f'{r["wall"]:.3f}' for r in offline) + ' s')
    cpu = {n: med(r['cpu'][n] for r in graph) for n in NODES}
    print('  CPU per control step [ms], all threads of each node while it spun: '
          + ', '.join(f'{n} {v * 1e3:.3f}' for n, v in cpu.items())
          + f'; all four {sum(cpu.values()) * 1e3:.3f} on {CORES} cores')
    main = {n: med(r['cpu_main'][n] for r in graph) for n in NODES}
    print('  of which in the Python main thread [ms]: '
          + ', '.join(f'{n} {v * 1e3:.3f}' for n, v in main.items())
          + ' (the rest: the DDS threads)')
    pub = graph[0]['published']
    n_pub = sum(pub.values()) / (steps + 1)
    n_del = sum(pub.get(t, 0) * k for t, k in SUBSCRIBERS.items()) / (steps + 1)
    per_msg = 0.5 * (pp['ping_cpu'] + pp['echo_cpu'])  # one publish and its delivery
    floor_cpu = n_del * per_msg
    print(f'  messages per control step: {n_pub:.1f} published, {n_del:.1f} delivered')
    print(f'  messaging floor: rclpy ping-pong round trip {pp["rtt"] * 1e6:.0f} us, CPU '
          f'{per_msg * 1e6:.0f} us per message (publish + delivery, both processes); x '
          f'{n_del:.1f} deliveries = {floor_cpu * 1e3:.2f} ms CPU per control step, '
          f'{floor_cpu / CORES * 1e3:.2f} ms wall on {CORES} cores at best')
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
