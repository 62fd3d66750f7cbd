"""``optimize_report``: write docs/optimization.md and its figures from the optimise tables."""

from __future__ import annotations

import sys
from collections.abc import Sequence
from pathlib import Path

from snake_study.cli.common import Parser, run_checked, writable_file, writable_folder


def main(argv: Sequence[str] | None = None) -> int:
    """`optimize_report OUT_MD FIG_DIR TABLE [TABLE ...] [--no-pictures] [--note TEXT]`."""
    p = Parser(prog="optimize_report",
               description="Write docs/optimization.md from sweep and optimize tables.")
    p.add_argument("out_md")
    p.add_argument("fig_dir")
    p.add_argument("tables", nargs="+")
    p.add_argument("--no-pictures", action="store_true", help="skip the simulated snapshots")
    p.add_argument("--note", default="", help="a paragraph under the title (provenance)")
    a = p.parse_args(argv)

    def run() -> int:
        from snake_study.optimize_report import write_report
        for path in a.tables:
            if not Path(path).is_file():
                p.error(f"{path!r} is not a table file")
        writable_folder(p, "fig_dir", a.fig_dir)
        writable_file(p, "out_md", a.out_md, make_folders=True)
        write_report(a.tables, a.out_md, a.fig_dir, pictures=not a.no_pictures, note=a.note)
        print(f"optimize_report: {a.out_md}")
        return 0

    return run_checked(p, run)


if __name__ == "__main__":
    sys.exit(main())
