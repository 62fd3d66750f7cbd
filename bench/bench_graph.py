"""ROS graph benchmark: the check case (sidewinding, alpha 1.0, omega 5 rad/s, env f; 16 links,
10 ms control period) through the lockstep four-node graph (launcher.run_graph) and through the
offline engine (simulate), median of 3 runs each.

Printed: wall times (whole run and stepping), the real-time factor (t_end / stepping wall
time), control steps per second, and the graph's overhead per control step,
(graph stepping time - offline time) / steps, against the 1 ms target.

Run: `make bench` (or `python bench/bench_graph.py [--repeats N]` after
`source scripts/env.sh`).
"""

from __future__ import annotations

import argparse
import os
import statistics
import tempfile
import time
from pathlib import Path

from snake_gait_controller.launcher import run_graph
from snake_gait_controller.simulation import Case, simulate

CHECK = dict(gait='sidewinding', alpha=1.0, omega=5.0, c_xo=0.1, c_yo=0.5)  # env f
TARGET_OVERHEAD = 1e-3  # s per control step


def graph_once(run_dir: Path) -> dict:
    t0 = time.perf_counter()
    s = run_graph(**CHECK, links=16, control_period=0.01, mode='lockstep', run_dir=run_dir,
                  timeout=600)
    total = time.perf_counter() - t0  # start of the processes to all of them stopped
    if not s.get('complete') or s.get('fallback_steps'):
        raise RuntimeError(f'graph run incomplete or with fallback steps: {s["run_dir"]}')
    return {'total': total, 'launch_to_summary': s['wall_time'],
            'stepping': s['wall_time_steps'], 'steps': s['steps'], 't_end': s['t_end']}


def offline_once() -> dict:
    t0 = time.perf_counter()
    r = simulate(Case(**CHECK))
    return {'wall': time.perf_counter() - t0, 'steps': r.steps}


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

    med = statistics.median
    off_wall = med(r['wall'] for r in offline)
    g_total = med(r['total'] for r in graph)
    g_launch = med(r['launch_to_summary'] for r in graph)
    g_step = med(r['stepping'] for r in graph)
    steps, t_end = graph[0]['steps'], graph[0]['t_end']
    overhead = (g_step - off_wall) / steps

    print(f'check case: sidewinding alpha=1.0 omega=5 env f, 16 links, dt = 10 ms, '
          f't_end = {t_end:.6f} s, {steps} control steps (median of {a.repeats})')
    print(f'  {"":34}{"graph":>12}{"offline":>12}')
    print(f'  {"whole run wall time [s]":34}{g_total:12.3f}{off_wall:12.3f}'
          f'   (graph: processes started to stopped; launch to summary {g_launch:.3f} s)')
    print(f'  {"stepping wall time [s]":34}{g_step:12.3f}{off_wall:12.3f}'
          f'   (graph: first to last joint-state sample)')
    print(f'  {"real-time factor (t_end/stepping)":34}{t_end / g_step:12.2f}'
          f'{t_end / off_wall:12.2f}')
    print(f'  {"control steps per second":34}{steps / g_step:12.1f}{steps / off_wall:12.1f}'
          f'   (offline: {offline[0]["steps"]} RK4 steps over the same t_end)')
    print(f'  graph overhead per control step: {overhead * 1e3:.3f} ms '
          f'(target {TARGET_OVERHEAD * 1e3:.0f} ms: ratio {overhead / TARGET_OVERHEAD:.2f})')
    print('  graph runs: ' + ', '.join(f'{r["stepping"]:.3f}' for r in graph)
          + ' s stepping; offline: ' + ', '.join(f'{r["wall"]:.3f}' for r in offline) + ' s')
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
