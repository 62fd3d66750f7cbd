"""The launcher's command line: one case through the four-node ROS 2 graph (launcher.run_graph).

    python -m snake_gait_controller.launcher --gait sidewinding --alpha 1 --omega 5 --env f \
        --run-dir runs/demo [--mode lockstep] [--json]

Exit codes: 0 a clean run, 1 a run that failed or is not clean, 2 bad input (one line naming
the argument and its range, before anything starts), 130 Ctrl-C, 143 SIGTERM.
"""

from __future__ import annotations

import argparse
import json
import re
import signal
import sys

from snake_sim.parameters import ParameterError

from snake_gait_controller.launcher import GraphError, run_graph


def _flag(message: str) -> str:
    """"parameter 'c_xo' ..." -> "--c-xo: parameter 'c_xo' ..." (the argument to fix)."""
    m = re.search(r"parameter '(\w+)'", message)
    return f"--{m.group(1).replace('_', '-')}: {message}" if m else message


class _Parser(argparse.ArgumentParser):
    """argparse with a one-line error (and exit code 2)."""

    def error(self, message: str):
        self.exit(2, f'launcher: error: {message} (see --help)\n')


def _domain_id(text: str) -> int:
    value = int(text)
    if not 0 <= value <= 232:
        raise argparse.ArgumentTypeError(f'must be in [0, 232]; got {value}')
    return value


def _on_sigterm(signum, frame) -> None:
    raise SystemExit(128 + signum)  # unwinds run_graph's finally: the nodes are stopped


def main(argv: list[str] | None = None) -> int:
    from snake_sim.environments import ENVIRONMENTS

    from snake_gait_controller.grounding import GAITS

    ap = _Parser(prog='python -m snake_gait_controller.launcher',
                                 description='Run one case through the ROS 2 graph.')
    ap.add_argument('--gait', choices=GAITS, default='sidewinding')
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
    ap.add_argument('--domain-id', type=_domain_id, default=None, help='in [0, 232]')
    ap.add_argument('--timeout', type=float, default=180.0)
    ap.add_argument('--json', action='store_true', help='print the summary as one JSON line')
    a = ap.parse_args(argv)
    if a.c_xo is not None or a.c_yo is not None:
        if a.c_xo is None or a.c_yo is None:
            ap.error('give both --c-xo and --c-yo')
        c_xo, c_yo = a.c_xo, a.c_yo
    else:
        c_xo, c_yo = ENVIRONMENTS[a.env or 'f']
    for sig in (signal.SIGTERM, signal.SIGHUP):
        signal.signal(sig, _on_sigterm)
    try:
        s = run_graph(a.gait, a.alpha, a.omega, c_xo, c_yo, T=a.T, links=a.links,
                      periods=a.periods, control_period=a.control_period, mode=a.mode,
                      run_dir=a.run_dir, domain_id=a.domain_id, storage=a.storage,
                      timeout=a.timeout)
    except ParameterError as exc:
        sys.stderr.write(f'launcher: error: {_flag(str(exc))}\n')
        return 2
    except (GraphError, FileNotFoundError, OSError) as exc:
        sys.stderr.write(f'launcher: error: {exc}\n')
        return 1
    except KeyboardInterrupt:
        sys.stderr.write('launcher: interrupted: the nodes were stopped\n')
        return 130
    if a.json:
        print(json.dumps(s))
    else:
        print(f"speed {s['speed']:.6g} m/s  efficiency {s['efficiency']:.6g} m/J  "
              f"E_yaw {s['E_yaw']:.6g} J  E_pitch {s['E_pitch']:.6g} J  "
              f"wall {s['wall_time']:.2f} s\nrun folder: {s['run_dir']}")
    return 0
