"""``recover``: rebuild the bag of a recording cut short (a killed energy monitor): every
complete MCAP chunk, or every committed sqlite3 row, with a new metadata.yaml."""

from __future__ import annotations

import sys
from collections.abc import Sequence

from snake_study.cli.common import Parser, run_checked


def main(argv: Sequence[str] | None = None) -> int:
    p = Parser(prog="recover", description=__doc__)
    p.add_argument("bags", nargs="+", metavar="BAG", help="bag folder without metadata.yaml")
    a = p.parse_args(argv)

    def run() -> int:
        from snake_bags.recover import recover
        for bag in a.bags:
            r = recover(bag)
            total = sum(r.counts.values())
            print(f"recover: {r.bag}: {total} messages on {len(r.counts)} topics kept "
                  f"({r.chunks} complete chunks; {r.dropped_bytes} bytes of a cut-off tail "
                  "left out); the damaged file is kept as *.damaged")
        return 0

    return run_checked(p, run)


if __name__ == "__main__":
    sys.exit(main())
