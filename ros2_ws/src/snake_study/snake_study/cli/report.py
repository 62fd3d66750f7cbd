"""``report``: write docs/results.md and its figures from the sweep tables."""

from __future__ import annotations

import sys
from collections.abc import Sequence
from pathlib import Path

from snake_study.cli.common import Parser, run_checked, writable_file, writable_folder


def main(argv: Sequence[str] | None = None) -> int:
    """`report TABLE OUT_MD FIG_DIR [--dense T] [--end-links NAME=T ...] [--coulomb T ...
    [--coulomb-viscous T ...] [--coulomb-epsilon T]] [--format F]`."""
    p = Parser(prog="report", description="Write docs/results.md from sweep tables.")
    p.add_argument("table")
    p.add_argument("out_md")
    p.add_argument("fig_dir")
    p.add_argument("--dense", help="extra samples (e.g. log-uniform omega) to add to the fronts")
    p.add_argument("--end-links", nargs="*", default=[], metavar="NAME=TABLE",
                   help="SW/SL tables under another end-link convention")
    p.add_argument("--coulomb", nargs="*", default=[], metavar="TABLE",
                   help="the study under Coulomb friction (one or more tables)")
    p.add_argument("--coulomb-viscous", nargs="*", default=[], metavar="TABLE",
                   help="the viscous law on the Coulomb tables' samples")
    p.add_argument("--coulomb-epsilon", nargs="*", default=[], metavar="TABLE",
                   help="Coulomb samples at several slip speeds (one or more tables; the "
                   "set-valued step's rows: the limit, epsilon 0)")
    p.add_argument("--format", default="png", choices=("png", "svg", "pdf"))
    p.add_argument("--engine", choices=("planar", "mujoco"),
                   help="the rows of this engine (default: the one the table holds)")
    a = p.parse_args(argv)
    variants = {}
    for item in a.end_links:
        name, _, path = item.partition("=")
        if not path:
            p.error(f"--end-links takes NAME=TABLE; got {item!r}")
        variants[name] = path

    def run() -> int:
        from snake_study.report import write_results_report
        for path in (a.table, a.dense, *a.coulomb, *a.coulomb_viscous, *a.coulomb_epsilon,
                     *variants.values()):
            if path is not None and not Path(path).is_file():
                p.error(f"{path!r} is not a sweep table file")
        writable_folder(p, "fig_dir", a.fig_dir)
        writable_file(p, "out_md", a.out_md, make_folders=True)
        claims = write_results_report(a.table, a.out_md, a.fig_dir, fmt=a.format,
                                      dense=a.dense, end_links=variants, engine=a.engine,
                                      coulomb=a.coulomb, coulomb_viscous=a.coulomb_viscous,
                                      coulomb_epsilon=a.coulomb_epsilon)
        held = {r: sum(c[key] == "holds" for c in claims)
                for r, key in (("joint", "verdict"), ("motor", "verdict_motor"))}
        print(f"report: {a.out_md}: " + ", ".join(
            f"{n} of {len(claims)} claims hold under the {r} reading" for r, n in held.items()))
        return 0

    return run_checked(p, run)


if __name__ == "__main__":
    sys.exit(main())
