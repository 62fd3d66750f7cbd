"""The lockstep critical path's floor on this machine: bench/_three_hop.py's three-process rclpy
cycle (sim -> gait -> torque -> sim, three sequential hops, nothing pipelined; or pipelined with
a lookahead, as the graph), per executor, message set and QoS; ``--repeats`` runs of each
configuration; per run the mean cycle (N cycles / their wall time), the median over the runs.

Run: `python bench/bench_three_hop.py [--n 2000] [--repeats 3] [--config events,tiny,reliable
...]` after `source scripts/env.sh`. Extra environment (e.g. a Fast DDS XML profile in
FASTRTPS_DEFAULT_PROFILES_FILE) reaches the three processes as it is.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
from pathlib import Path

from snake_bringup.domains import domain

CONFIGS = ('events,tiny,reliable', 'single,tiny,reliable', 'waitset,tiny,reliable',
           'events,ours,reliable', 'waitset,ours,reliable', 'events,tiny,best_effort',
           'events,ours,reliable,4')


def run_once(config: str, n: int) -> dict:
    executor, msgs, qos, *rest = config.split(',')
    script = str(Path(__file__).with_name('_three_hop.py'))
    opts = ['--executor', executor, '--msgs', msgs, '--qos', qos,
            '--lookahead', rest[0] if rest else '0']
    with domain(None) as dom:
        env = dict(os.environ, ROS_DOMAIN_ID=str(dom), ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST')
        procs = [subprocess.Popen([sys.executable, script, role, str(n), *opts], env=env,
                                  stdout=subprocess.PIPE, text=True)
                 for role in ('torque', 'gait', 'sim')]
        res: dict = {}
        for p in procs:
            out, _ = p.communicate(timeout=180)
            res.update(json.loads(out.strip().splitlines()[-1]))
    return res


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--n', type=int, default=2000)
    ap.add_argument('--repeats', type=int, default=3)
    ap.add_argument('--config', nargs='*', default=list(CONFIGS),
                    help='executor,msgs,qos[,lookahead]: events|single|waitset, tiny|ours, '
                    'reliable|best_effort, 0 (three sequential hops, default) or L > 0 '
                    '(pipelined as the graph)')
    a = ap.parse_args(argv)
    med = statistics.median
    print(f'{"executor,msgs,qos":28}{"cycle [us]":>12}{"sim cpu":>10}{"gait cpu":>10}'
          f'{"torque cpu":>12}{"publish wall/cpu":>20}  (us; per cycle; median of {a.repeats})')
    for config in a.config:
        runs = [run_once(config, a.n) for _ in range(a.repeats)]
        cyc = med(r['cycle'] for r in runs)
        cpu = [med(r[f'{role}_cpu'] for r in runs) for role in ('sim', 'gait', 'torque')]
        print(f'{config:28}{cyc * 1e6:12.0f}' + ''.join(f'{c * 1e6:10.0f}' for c in cpu[:2])
              + f'{cpu[2] * 1e6:12.0f}'
              + f'{med(r["torque_pub_wall"] for r in runs) * 1e6:12.0f}/'
              + f'{med(r["torque_pub_cpu"] for r in runs) * 1e6:.0f}   runs: '
              + ', '.join(f'{r["cycle"] * 1e6:.0f}' for r in runs), flush=True)
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
