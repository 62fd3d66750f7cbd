"""``fronts``: Pareto-front analysis of a sweep table (summary, JSON, Figs 12-14, 17)."""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Sequence
from pathlib import Path

from snake_study.cli.common import Parser, run_checked, strict_json, writable_folder
from snake_study.fronts import analyse, load_table, summary_lines
from snake_study.plots import plot_all


def build_parser() -> argparse.ArgumentParser:
    p = Parser(prog="fronts", description=__doc__)
    p.add_argument("table", metavar="TABLE.csv", help="table written by `sweep`")
    p.add_argument("--plots", metavar="DIR", help="write the figures into DIR")
    p.add_argument("--format", default="png", help="figure format: png|svg|pdf (png)")
    p.add_argument("--json", action="store_true", help="print the analysis as JSON instead")
    p.add_argument("--engine", choices=("planar", "mujoco"),
                   help="the rows of this engine (default: the one the table holds)")
    return p


def main(argv: Sequence[str] | None = None) -> int:
    """Print the per-environment summary (or JSON) and write the plots."""
    p = build_parser()
    a = p.parse_args(argv)
    if a.format not in ("png", "svg", "pdf"):
        p.error(f"--format must be one of png, svg, pdf; got {a.format!r}")
    if not Path(a.table).is_file():
        p.error(f"TABLE.csv must be an existing sweep table; got {a.table!r}")
    if a.plots:
        writable_folder(p, "--plots", a.plots)

    def run() -> int:
        rows = load_table(a.table, a.engine)  # TableError (a ValueError): one line, exit 2
        an = analyse(rows)
        if a.json:
            json.dump(strict_json(an), sys.stdout, indent=1, allow_nan=False)
            print()
        else:
            for line in summary_lines(an):
                print(line)
        sys.stdout.flush()
        if a.plots:
            for path in plot_all(rows, a.plots, a.format, analysis=an).values():
                print(f"wrote {path}", file=sys.stderr)
        return 0

    return run_checked(p, run)


if __name__ == "__main__":
    sys.exit(main())
