"""``analyze``: figures of recorded runs (bags), Fig. 11-style plots, speed-efficiency scatter.

``analyze BAG [BAG ...] [--plot] [--out DIR] [--json]``; ``analyze --sweep TABLE [...]`` hands
the remaining arguments to ``fronts`` (Pareto analysis of a sweep table).
"""

from __future__ import annotations

import json
import math
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from snake_study.cli.common import Parser, quiet_broken_pipe, strict_json

COLUMNS = (  # (heading, key, format)
    ("run", "run", "s"), ("gait", "gait", "s"), ("pattern", "pattern", "s"),
    ("k_phi", "k_phi", ".4g"), ("lift_phase", "lift_phase", ".4g"),
    ("lift_windows", "lift_windows", "d"), ("alpha[rad]", "alpha", ".4g"),
    ("omega[rad/s]", "omega", ".4g"), ("T", "T", ".4g"), ("links", "links", "d"),
    ("c_xo", "c_xo", ".4g"), ("c_yo", "c_yo", ".4g"), ("friction", "friction", "s"),
    ("t_end[s]", "t_end", ".4g"),
    ("distance[m]", "distance", ".4g"), ("speed[m/s]", "speed", ".4g"),
    ("efficiency[m/J]", "efficiency", ".4g"), ("E_yaw[J]", "E_yaw", ".4g"),
    ("E_pitch[J]", "E_pitch", ".4g"), ("E_pitch_ratio", "E_pitch_ratio", ".3f"),
    ("reading", "energy_reading", "s"), ("complete", "complete", "cut"), ("clean", "clean", "b"),
)


def build_parser() -> Parser:
    p = Parser(prog="analyze", description=__doc__,
               epilog="analyze --sweep TABLE.csv [fronts options]: see `fronts --help`")
    p.add_argument("bags", nargs="+", metavar="BAG", help="rosbag2 folder (or a run folder)")
    p.add_argument("--plot", action="store_true",
                   help="write <bag>_run.png per bag and, for several bags, runs_scatter.png")
    p.add_argument("--out", metavar="DIR", help="write the plots into DIR (default: beside "
                   "each bag; the scatter into the current folder)")
    p.add_argument("--json", action="store_true", help="one JSON object per run and line")
    return p




def _cell(v: Any, fmt: str) -> str:
    if v is None:
        return "unknown"
    if isinstance(v, bool):
        return "yes" if v else ("NO (cut short)" if fmt == "cut" else "NO")
    if isinstance(v, float) and not math.isfinite(v):
        return "nan"
    return format(v, fmt)


def table_lines(rows: Sequence[dict[str, Any]]) -> list[str]:
    """A readable fixed-width table, one row per run."""
    cells = [[h for h, _, _ in COLUMNS]]
    cells += [[_cell(r.get(k), f) for _, k, f in COLUMNS] for r in rows]
    width = [max(len(row[j]) for row in cells) for j in range(len(COLUMNS))]
    return ["  ".join(c.rjust(w) if j > 2 else c.ljust(w) for j, (c, w) in
                      enumerate(zip(row, width, strict=True))).rstrip() for row in cells]


def _run_names(paths: Sequence[Path]) -> list[str]:
    """A short name per bag: its folder name, with the parent's where names repeat."""
    names = [p.name for p in paths]
    return [f"{p.parent.name}_{p.name}" if names.count(p.name) > 1 else p.name
            for p in paths]


def _analyze(a: Any, p: Parser) -> int:
    from snake_bags.bag_analysis import BagError, read_run, resolve_bag
    from snake_bags.run_figures import run_figures
    runs, rows, paths = [], [], []
    for bag in a.bags:
        try:
            paths.append(resolve_bag(bag))
            runs.append(read_run(bag))
        except BagError as exc:
            p.error(str(exc))
        rows.append(run_figures(runs[-1]))
    for name, row in zip(_run_names(paths), rows, strict=True):
        row["run"] = name
    if a.json:
        for row in rows:
            print(json.dumps(strict_json(row), sort_keys=False, allow_nan=False))
    else:
        print("\n".join(table_lines(rows)))
    cut = [r["run"] for r in rows if not r["complete"]]
    if cut:
        print(f"analyze: warning: incomplete run (cut short, or recorded without its settings): "
              f"{', '.join(cut)}", file=sys.stderr)
    for r in rows:
        if r["faults"] and r["complete"]:  # run_checks.run_faults: as the run saw them
            print(f"analyze: warning: run {r['run']} not clean: {'; '.join(r['faults'])}",
                  file=sys.stderr)
        for c in r["changes"]:
            print(f"analyze: run {r['run']}: run-time change from step {c.get('step')}: "
                  + ", ".join(f"{k}={v}" for k, v in c.items() if k != "step"), file=sys.stderr)
    if a.plot:
        from snake_study.plots import plot_run, plot_runs_scatter
        out = Path(a.out) if a.out else None
        for run, row, bag in zip(runs, rows, paths, strict=True):
            png = (out / f"{row['run']}_run.png") if out else bag.parent / f"{bag.name}_run.png"
            print(f"wrote {plot_run(run, png)}", file=sys.stderr)
        if len(rows) > 1:
            png = (out or Path.cwd()) / "runs_scatter.png"
            print(f"wrote {plot_runs_scatter(rows, png)}", file=sys.stderr)
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    """Print the figures of each bag (table or JSON lines) and write the plots."""
    args = list(sys.argv[1:] if argv is None else argv)
    if "--sweep" in args:
        from snake_study.cli.fronts import main as fronts_main
        args.remove("--sweep")
        return fronts_main(args)
    p = build_parser()
    a = p.parse_args(args)
    try:
        return _analyze(a, p)
    except BrokenPipeError:  # | head
        return quiet_broken_pipe()
    except KeyboardInterrupt:
        return 130
    except OSError as exc:
        p.error(f"{exc.filename or ''}: {exc.strerror or exc}")


if __name__ == "__main__":
    sys.exit(main())
