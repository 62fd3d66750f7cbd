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

Deliveries per step: each topic's publishes (the nodes' counts) times its subscriptions in the
lockstep graph, read off the checkout's own topic table (``Topic.subscribers``, which the node
tests check against each node's subscriptions, plus the energy monitor, which records every
topic but its own; a checkout from before the table named them: its bench's hand-kept dict).

``--baseline REF`` (``make bench``: the commit before the branch's work, the merge-base with
main) builds REF in a git worktree under the temp dir (scripts/setup.sh there; its .venv is
this checkout's, the requirements being the same) and runs its graph and this one alternately,
``--repeats`` each, every run a process of its own checkout's environment; it prints the
figures of both side by side and their ratios (this / REF). ``--baseline ''``: this one alone.

Run: `make bench` (or `python bench/bench_graph.py [--repeats N] [--baseline REF]` after
`source scripts/env.sh`).
"""

from __future__ import annotations

import argparse
import json
import os
import re
import shlex
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

CHECK = dict(gait='sidewinding', alpha=1.0, omega=5.0, c_xo=0.1, c_yo=0.5)  # env f
TARGET_OVERHEAD, TARGET_RTF = 0.5e-3, 10.0  # s per control step; t_end / stepping time
EARLIER_OVERHEAD, EARLIER_RTF = 0.87e-3, 5.6  # the figures of an earlier session
NODES = ('simulator', 'gait', 'torque', 'energy_monitor')
BASE_COMMIT = '0a2396f'  # the commit before this branch's work (when main is not an ancestor)
ROOT = Path(__file__).resolve().parents[1]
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


def graph_once(run_dir: Path, domain_id: int | None = None) -> dict:
    """One lockstep run of the check case with the snake_bringup on the path (this checkout's
    or, in a child process, the baseline's)."""
    from snake_bringup.launcher import run_graph
    t0 = time.perf_counter()
    s = run_graph(**CHECK, links=16, control_period=0.01, mode='lockstep', run_dir=run_dir,
                  timeout=600, domain_id=domain_id)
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
            'published': published,
            'figures': {k: s[k] for k in ('speed', 'efficiency', 'E_yaw', 'E_pitch')}}


def table_subscribers() -> dict[str, int]:
    """Subscriptions of each topic in the lockstep graph of the checkout on the path, from its
    topic table: the nodes it names as taking the topic, and the energy monitor, which records
    every topic but its own. A checkout whose table does not name them (before the field):
    the SUBSCRIBERS dict its own bench/bench_graph.py kept by hand."""
    from snake_ros_common.topics import TOPICS, resolve
    if all(hasattr(t, 'subscribers') for t in TOPICS.values()):
        return {resolve(t.name): len(t.subscribers) + (t.publisher != 'energy_monitor')
                for t in TOPICS.values()}
    import ast
    tree = ast.parse((Path(os.environ['SNAKE_ROOT']) / 'bench/bench_graph.py').read_text())
    for node in ast.walk(tree):
        if isinstance(node, ast.Assign) and getattr(node.targets[0], 'id', '') == 'SUBSCRIBERS':
            return ast.literal_eval(node.value)
    raise RuntimeError('no subscriber table in that checkout')


def clean_env() -> dict[str, str]:
    """An environment without this checkout's (scripts/env.sh of another one sources into it)."""
    keep = {k: os.environ[k] for k in ('HOME', 'USER', 'LANG', 'TMPDIR') if k in os.environ}
    return {**keep, 'PATH': os.environ.get('PATH', '/usr/local/bin:/usr/bin:/bin'),
            'ROS_AUTOMATIC_DISCOVERY_RANGE': 'LOCALHOST'}


def arm_once(root: Path, run_dir: Path) -> dict:
    """One run of the checkout at ``root``, in a process of its own environment (a clean one:
    scripts/env.sh of that checkout), its deliveries counted by its own topic table."""
    from snake_bringup.domains import domain
    with domain(None) as dom:
        cmd = (f'source {shlex.quote(str(root / "scripts/env.sh"))} >/dev/null && exec python '
               f'{shlex.quote(__file__)} --one {shlex.quote(str(run_dir))} --domain {dom}')
        p = subprocess.run(['bash', '-c', cmd], capture_output=True, text=True, timeout=900,
                           env=clean_env())
    if p.returncode != 0:
        raise RuntimeError(f'{root}: graph run failed ({p.returncode}):\n{p.stderr[-3000:]}')
    r = json.loads(p.stdout.strip().splitlines()[-1])
    r['deliveries'] = sum(n * r['subscribers'].get(t, 0) for t, n in r['published'].items())
    return r


def offline_once() -> dict:
    from snake_model.engine.simulation import Case, simulate
    t0 = time.perf_counter()
    r = simulate(Case(**CHECK))
    return {'wall': time.perf_counter() - t0, 'steps': r.steps}


def ping_pong(n: int = 2000) -> dict:
    """Round trip and CPU per round trip of bench/_pingpong.py on a private domain."""
    from snake_bringup.domains import domain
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


def baseline_checkout(ref: str) -> Path:
    """A built worktree of ``ref`` under the temp dir (reused when it is there and built)."""
    sha = subprocess.run(['git', '-C', str(ROOT), 'rev-parse', '--verify', f'{ref}^{{commit}}'],
                         capture_output=True, text=True, check=True).stdout.strip()
    path = Path(tempfile.gettempdir()) / f'snake_bench_{sha[:12]}'
    if not (path / '.git').exists():
        subprocess.run(['git', '-C', str(ROOT), 'worktree', 'add', '--detach', str(path), sha],
                       check=True, capture_output=True)
    if not (path / '.venv').exists():  # the same pins: this checkout's venv serves
        same = subprocess.run(['git', '-C', str(ROOT), 'diff', '--quiet', sha, 'HEAD', '--',
                               'requirements.txt']).returncode == 0
        if same:
            (path / '.venv').symlink_to(ROOT / '.venv')
    print(f'baseline {ref} = {sha[:12]}: building {path} (scripts/setup.sh)', flush=True)
    subprocess.run(['bash', str(path / 'scripts/setup.sh')], check=True,
                   stdout=subprocess.DEVNULL, env=clean_env())
    return path


def default_baseline() -> str:
    """The merge-base with main, or the commit before this branch's work where main has moved
    on past it."""
    p = subprocess.run(['git', '-C', str(ROOT), 'merge-base', 'HEAD', 'main'],
                       capture_output=True, text=True)
    head = subprocess.run(['git', '-C', str(ROOT), 'rev-parse', 'HEAD'], capture_output=True,
                          text=True).stdout.strip()
    base = p.stdout.strip()
    return BASE_COMMIT if p.returncode != 0 or base == head else base


def summarize(graph: list[dict], off_wall: float) -> dict:
    med = statistics.median
    steps = graph[0]['steps']
    return {
        'steps': steps, 't_end': graph[0]['t_end'],
        'total': med(r['total'] for r in graph),
        'launch': med(r['launch_to_summary'] for r in graph),
        'stepping': med(r['stepping'] for r in graph),
        'overhead': med((r['stepping'] - off_wall) / r['steps'] for r in graph),
        'rtf': med(r['t_end'] / r['stepping'] for r in graph),
        'cpu': {n: med(r['cpu'][n] for r in graph) for n in NODES},
        'cpu_main': {n: med(r['cpu_main'][n] for r in graph) for n in NODES},
        'published': med(sum(r['published'].values()) / (r['steps'] + 1) for r in graph),
        'delivered': med(r['deliveries'] / (r['steps'] + 1) for r in graph),
        'by_topic': {t: n * graph[0]['subscribers'].get(t, 0) / (steps + 1)
                     for t, n in sorted(graph[0]['published'].items())
                     if graph[0]['subscribers'].get(t, 0)},
        'figures': graph[0]['figures'],
        'runs': [r['stepping'] for r in graph],
    }


def report(name: str, g: dict, off_wall: float, offline: list[dict], pp: dict) -> None:
    steps, t_end = g['steps'], g['t_end']
    print(f'{name}: check case: sidewinding alpha=1.0 omega=5 env f, 16 links, dt = 10 ms, '
          f't_end = {t_end:.6f} s, {steps} control steps')
    print(f'  {"":34}{"graph":>12}{"offline":>12}')
    print(f'  {"whole run wall time [s]":34}{g["total"]:12.3f}{off_wall:12.3f}'
          f'   (graph: processes started to stopped; launch to summary {g["launch"]:.3f} s)')
    print(f'  {"stepping wall time [s]":34}{g["stepping"]:12.3f}{off_wall:12.3f}'
          f'   (graph: first to last joint-state sample)')
    print(f'  {"real-time factor (t_end/stepping)":34}{g["rtf"]:12.2f}{t_end / off_wall:12.2f}')
    print(f'  {"control steps per second":34}{steps / g["stepping"]:12.1f}'
          f'{steps / off_wall:12.1f}   (offline: {offline[0]["steps"]} RK4 steps)')
    o, rtf = g['overhead'], g['rtf']
    print(f'  graph overhead per control step: {o * 1e3:.3f} ms (target '
          f'{TARGET_OVERHEAD * 1e3:.1f} ms: ratio {o / TARGET_OVERHEAD:.2f}; earlier '
          f'{EARLIER_OVERHEAD * 1e3:.2f} ms: ratio {o / EARLIER_OVERHEAD:.2f})')
    print(f'  real-time factor: {rtf:.2f} (target {TARGET_RTF:.0f}: ratio {rtf / TARGET_RTF:.2f}; '
          f'earlier {EARLIER_RTF}: ratio {rtf / EARLIER_RTF:.2f})')
    print('  graph runs: ' + ', '.join(f'{v:.3f}' for v in g['runs']) + ' s stepping')
    cpu, main = g['cpu'], g['cpu_main']
    print('  CPU per control step [ms], all threads of each node while it spun: '
          + ', '.join(f'{n} {v * 1e3:.3f}' for n, v in cpu.items())
          + f'; all four {sum(cpu.values()) * 1e3:.3f} on {CORES} cores')
    print('  of which in the Python main thread [ms]: '
          + ', '.join(f'{n} {v * 1e3:.3f}' for n, v in main.items())
          + ' (the rest: the DDS threads)')
    print(f'  messages per control step: {g["published"]:.1f} published, '
          f'{g["delivered"]:.2f} delivered: '
          + ', '.join(f'{t} {v:.2f}' for t, v in g['by_topic'].items()))
    per_msg = 0.5 * (pp['ping_cpu'] + pp['echo_cpu'])  # one publish and its delivery
    floor_cpu = g['delivered'] * per_msg
    print(f'  messaging floor: rclpy ping-pong round trip {pp["rtt"] * 1e6:.0f} us, CPU '
          f'{per_msg * 1e6:.0f} us per message (publish + delivery, both processes); x '
          f'{g["delivered"]:.1f} deliveries = {floor_cpu * 1e3:.2f} ms CPU per control step, '
          f'{floor_cpu / CORES * 1e3:.2f} ms wall on {CORES} cores at best')
    print('  summary figures: ' + ', '.join(f'{k} {v:.10g}' for k, v in g['figures'].items()))


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--repeats', type=int, default=3)
    ap.add_argument('--baseline', default=None, metavar='REF',
                    help="git ref run alternately with this checkout (default: the merge-base "
                    "with main; '': none)")
    ap.add_argument('--keep-baseline', action='store_true',
                    help="keep the baseline's worktree (the next call reuses it)")
    ap.add_argument('--one', type=Path, help=argparse.SUPPRESS)  # a child: one run, JSON out
    ap.add_argument('--domain', type=int, help=argparse.SUPPRESS)
    a = ap.parse_args(argv)
    os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    if a.one is not None:
        print(json.dumps({**graph_once(a.one, a.domain), 'subscribers': table_subscribers()}))
        return 0

    ref = default_baseline() if a.baseline is None else a.baseline
    arms = {'this': ROOT}
    if ref:
        arms = {f'baseline {ref}': baseline_checkout(ref), 'this': ROOT}
    try:
        offline_once()  # warm-up: imports, caches
        offline = [offline_once() for _ in range(a.repeats)]
        graph: dict[str, list[dict]] = {name: [] for name in arms}
        with tempfile.TemporaryDirectory(prefix='bench_graph_') as tmp:
            for i in range(a.repeats):  # alternately: the machine's drift hits both alike
                for j, (name, root) in enumerate(arms.items()):
                    graph[name].append(arm_once(root, Path(tmp) / f'run{i}_{j}'))
        pp = ping_pong()
    finally:
        if ref and not a.keep_baseline:
            subprocess.run(['git', '-C', str(ROOT), 'worktree', 'remove', '--force',
                            str(arms[f'baseline {ref}'])], capture_output=True)
    off_wall = statistics.median(r['wall'] for r in offline)
    load = os.getloadavg()
    print(f'{time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime())}, {CORES} cores, load average '
          f'{load[0]:.1f} / {load[1]:.1f} / {load[2]:.1f} at the end; median of {a.repeats}; '
          f'offline ' + ', '.join(f'{r["wall"]:.3f}' for r in offline) + ' s')
    res = {name: summarize(runs, off_wall) for name, runs in graph.items()}
    for name, g in res.items():
        report(name, g, off_wall, offline, pp)
    if len(res) == 2:
        (bn, b), (tn, t) = res.items()
        print(f'side by side ({tn} / {bn}, medians of {a.repeats} runs each, alternated):')
        for label, key, fmt in (('deliveries per step', 'delivered', '.2f'),
                                ('publishes per step', 'published', '.2f'),
                                ('overhead per step [ms]', 'overhead', '.3f'),
                                ('real-time factor', 'rtf', '.2f')):
            scale = 1e3 if key == 'overhead' else 1.0
            bv, tv = b[key] * scale, t[key] * scale
            print(f'  {label:26}{bv:10{fmt}}{tv:10{fmt}}   ratio {tv / bv:.2f}')
        same = {k: t['figures'][k] / b['figures'][k] - 1 for k in t['figures']}
        print('  summary figures, relative difference: '
              + ', '.join(f'{k} {v:+.2e}' for k, v in same.items()))
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
