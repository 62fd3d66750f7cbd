"""The launcher's command line: one case through the four-node ROS 2 graph (launcher.run_graph).

    python -m snake_bringup.launcher --gait sidewinding --alpha 1 --omega 5 --env f \
        --run-dir runs/demo [--mode lockstep] [--json]
    python -m snake_bringup.launcher --settings best_pattern_f.yaml --run-dir runs/f

The grounding rule is the gait's criterion unless --k-phi, --lift-phase, --lift-windows make
it another lifting pattern (lifting_patterns). ``--settings FILE`` reads the options from a
YAML mapping (keys: the long options, with '_' or '-'); options on the command line override
it. FILE is a path, or the name of a file in the package's config/ folder (installed under
share/snake_bringup/config/: best_pattern_f.yaml is the best lifting pattern found for
environment (f), docs/optimization.md).

Exit codes: 0 a clean run, 1 a run that failed or is not clean, 2 bad input (one line naming
the argument and its range, before anything starts), 130 Ctrl-C, 143 SIGTERM.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import signal
import sys
from pathlib import Path
from typing import Any

from snake_model.fields import LAUNCHER, add_field_arguments, fields_of
from snake_ros_common.parameters import ParameterError

from snake_bringup.graph_params import RunSettings
from snake_bringup.launcher import GraphError, run_graph

# the launcher's run options: the table's launcher fields (snake_model.fields); env gives
# c_xo and c_yo unless both are given
LAUNCHER_OPTIONS = tuple(f.name for f in fields_of(LAUNCHER))
RUN_FIELDS = tuple(n for n in LAUNCHER_OPTIONS if n not in ('env', 'c_xo', 'c_yo'))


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


PACKAGE = 'snake_bringup'
NOT_SETTINGS = ('settings', 'json', 'help')  # options a settings file cannot give


def find_settings(name: str) -> Path:
    """The settings file ``name``: a path, else config/<name> of the package (installed
    share/ under AMENT_PREFIX_PATH, or the source tree). FileNotFoundError if none."""
    places = [Path(name)]
    if not os.path.isabs(name):
        places += [Path(p) / 'share' / PACKAGE / 'config' / name
                   for p in os.environ.get('AMENT_PREFIX_PATH', '').split(os.pathsep) if p]
        places.append(Path(__file__).resolve().parents[1] / 'config' / name)
    for place in places:
        if place.is_file():
            return place
    raise FileNotFoundError(f'{name}: no such file, nor in the config/ folder of {PACKAGE}')


def read_settings(name: str) -> dict[str, Any]:
    """The run settings of a YAML file (find_settings): {option dest: value}. Raises
    ValueError (one line naming the file) for a file that is not a mapping of scalars."""
    import yaml

    path = find_settings(name)
    try:
        data = yaml.safe_load(path.read_text())
    except (OSError, UnicodeDecodeError, yaml.YAMLError, RecursionError) as exc:  # deep nesting
        raise ValueError(f'{path}: not a readable YAML file ({type(exc).__name__})') from None
    if not isinstance(data, dict):
        raise ValueError(f'{path}: must be a YAML mapping of option: value')
    out = {}
    for key, value in data.items():
        if not isinstance(key, str) or isinstance(value, (dict, list, bool)) or value is None:
            raise ValueError(f'{path}: {key!r} must be an option name with one number or '
                             f'word; got {value!r}')
        out[key.replace('-', '_')] = value
    return out


def _settings_argv(ap: argparse.ArgumentParser, name: str) -> list[str]:
    """The argv a settings file stands for (checked by the parser as if typed)."""
    try:
        values = read_settings(name)
    except (ValueError, FileNotFoundError) as exc:
        ap.error(f'--settings: {exc}')
    flags = {a.dest: a.option_strings[0] for a in ap._actions
             if a.option_strings and a.dest not in NOT_SETTINGS}
    argv = []
    for key, value in values.items():
        if key not in flags:
            ap.error(f"--settings: {name}: unknown option {key!r} (known: "
                     f"{', '.join(sorted(flags))})")
        argv += [flags[key], repr(value) if isinstance(value, float) else str(value)]
    return argv


def _on_sigterm(signum, frame) -> None:
    """One line that says the run is cut short, then unwind run_graph's finally (which stops
    the nodes) with exit code 128 + signum, as a Ctrl-C tells its own line."""
    sys.stderr.write(f'launcher: {signal.Signals(signum).name}: stopping the nodes; the run is '
                     'cut short, not a result\n')
    raise SystemExit(128 + signum)


def main(argv: list[str] | None = None) -> int:
    from snake_model.physics.environments import ENVIRONMENTS
    ap = _Parser(prog='python -m snake_bringup.launcher',
                 description='Run one case through the ROS 2 graph.')
    add_field_arguments(ap, LAUNCHER_OPTIONS, defaults={'env': None, 'c_xo': None, 'c_yo': None},
                        notes={'env': 'default f unless --c-xo/--c-yo',
                               'k_phi': "<= 0: the gait's (default)"})
    ap.add_argument('--run-dir', default=None)
    ap.add_argument('--domain-id', type=_domain_id, default=None, help='in [0, 232]')
    ap.add_argument('--timeout', type=float, default=180.0)
    ap.add_argument('--json', action='store_true', help='print the summary as one JSON line')
    ap.add_argument('--settings', metavar='FILE', help='options from a YAML file (see above)')
    argv = sys.argv[1:] if argv is None else list(argv)
    a = ap.parse_args(argv)
    if a.settings:  # the file's options first: those on the command line win
        a = ap.parse_args(_settings_argv(ap, a.settings) + argv)
    if a.c_xo is not None or a.c_yo is not None:
        if a.c_xo is None or a.c_yo is None:
            ap.error('give both --c-xo and --c-yo')
        c_xo, c_yo = a.c_xo, a.c_yo
    else:
        c_xo, c_yo = ENVIRONMENTS[a.env or 'f']
    for sig in (signal.SIGTERM, signal.SIGHUP):
        signal.signal(sig, _on_sigterm)
    try:
        settings = RunSettings(**{name: getattr(a, name) for name in RUN_FIELDS},
                               c_xo=c_xo, c_yo=c_yo)
        s = run_graph(settings, run_dir=a.run_dir, domain_id=a.domain_id, timeout=a.timeout)
    except ParameterError as exc:
        sys.stderr.write(f'launcher: error: {_flag(str(exc))}\n')
        return 2
    except (GraphError, FileNotFoundError, OSError) as exc:
        sys.stderr.write(f'launcher: error: {exc}\n')
        return 1
    except KeyboardInterrupt:
        sys.stderr.write('launcher: interrupted: the nodes were stopped\n')
        return 130
    if s.get('status') == 'infeasible':  # a result, as offline: said, not an error
        sys.stderr.write(f"launcher: status infeasible: {s.get('infeasible_steps')} of "
                         f"{s.get('steps')} steps had no equilibrium (no grounded link, or "
                         f"none that holds the shape): all links grounded there, as offline\n")
    if a.json:
        print(json.dumps(s))
    else:
        print(f"gait {s.get('gait')}  k_phi {s.get('k_phi')}  lift_phase {s.get('lift_phase')}  "
              f"lift_windows {s.get('lift_windows')}  ({s.get('pattern')} rule)")
        print(f"speed {s['speed']:.6g} m/s  efficiency {s['efficiency']:.6g} m/J  "
              f"E_yaw {s['E_yaw']:.6g} J  E_pitch {s['E_pitch']:.6g} J  "
              f"wall {s['wall_time']:.2f} s\nrun folder: {s['run_dir']}")
    return 0
