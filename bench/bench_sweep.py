"""Sweep benchmark: simulations per second of the batched engine on local processes, the
projected time of the paper's full study (1,500 samples x 3 gaits x 8 environments), and the
agreement of the batched engine with `simulate` on 100 random cases.

Run: `make bench` (or `python bench/bench_sweep.py [SAMPLES]` after `source scripts/env.sh`).
Target (issue 4): the full sweep in under 30 minutes on this 2-core machine.
"""

import os
import random
import sys
import tempfile
import time
from pathlib import Path

from snake_gait_controller.simulation import Case, simulate
from snake_gait_controller.sweep import GAITS, plan, read_table, run_sweep, sample_cases
from snake_sim.environments import ENVIRONMENTS

FULL = 1500 * len(GAITS) * len(ENVIRONMENTS)


def throughput(samples: int, workers: int) -> tuple[float, list[dict]]:
    cases = plan(GAITS, list(ENVIRONMENTS), sample_cases(samples, seed=12345))
    with tempfile.TemporaryDirectory() as tmp:
        table = Path(tmp) / "bench.csv"
        t0 = time.perf_counter()
        run_sweep(cases, table, workers=workers, progress=False)
        wall = time.perf_counter() - t0
        rows = read_table(table)
    return len(cases) / wall, rows


def agreement(rows: list[dict], count: int = 100) -> float:
    """Largest relative difference in speed or efficiency, batched engine vs simulate."""
    worst = 0.0
    for row in random.Random(7).sample(rows, min(count, len(rows))):
        case = Case(row["gait"], float(row["alpha"]), float(row["omega"]), float(row["c_xo"]),
                    float(row["c_yo"]))
        alone = simulate(case)
        for key in ("speed", "efficiency"):
            worst = max(worst, abs(float(row[key]) / getattr(alone, key) - 1.0))
    return worst


def main() -> None:
    samples = int(sys.argv[1]) if len(sys.argv) > 1 else 20
    workers = os.cpu_count() or 1
    rate, rows = throughput(samples, workers)
    print(f"sweep of {len(rows)} simulations ({samples} samples x 3 gaits x 8 environments) on "
          f"{workers} processes: {rate:.1f} simulations/s")
    full = FULL / rate
    verdict = "meets" if full < 1800 else "MISSES"
    print(f"projected full paper sweep ({FULL} simulations): {full / 60:.1f} min "
          f"({verdict} the 30 min target; ratio {full / 1800:.2f})")
    worst = agreement(rows)
    print(f"batched engine vs simulate on {min(100, len(rows))} cases: largest relative "
          f"difference in speed/efficiency {worst:.2e} (target < 1e-4)")


if __name__ == "__main__":
    main()
