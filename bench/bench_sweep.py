"""Sweep benchmark: the same small sweep through the `sweep` command of this tree and of the
numpy engine it replaced (commit BASELINE), side by side, and the projection of the paper's
full study (1,500 samples x 3 gaits x 8 environments) on this machine's cores.

Run: `make bench` (or `python bench/bench_sweep.py [SAMPLES]` after `source scripts/env.sh`).
Target: the full study (`make sweep`, every table and the report) within 2 minutes.
"""

import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from _baseline import BASELINE, baseline_tree

FULL = 1500 * 3 * 8
SWEEP_ALL = FULL + 200 * 3 * 8 + 2 * 300 * 2 * 8  # make sweep: paper, dense, two end-link tables


def sweep_rate(env: dict, samples: int, out: Path) -> float:
    cmd = [sys.executable, "-m", "snake_study.cli.sweep", "--out", str(out),
           "--samples", str(samples), "--seed", "99", "--workers", str(os.cpu_count() or 1)]
    t0 = time.perf_counter()
    subprocess.run(cmd, env=env, check=True, capture_output=True)
    return samples * 24 / (time.perf_counter() - t0)


def main() -> None:
    import argparse

    ap = argparse.ArgumentParser(description="sweep throughput benchmark (make bench)")
    ap.add_argument("samples", nargs="?", type=int, default=30,
                    metavar="SAMPLES", help="(omega, alpha) samples per gait and env, 1-1500 (30)")
    samples = ap.parse_args().samples
    if not 1 <= samples <= 1500:
        ap.error(f"SAMPLES must be in [1, 1500]; got {samples}")
    with tempfile.TemporaryDirectory() as tmp:
        old_env = baseline_tree(Path(tmp) / "baseline")
        new_rates, old_rates = [], []
        for r in range(2):  # alternate: both engines see the same machine (the old one once)
            new_rates.append(sweep_rate(dict(os.environ), samples, Path(tmp) / f"new{r}.csv"))
            if old_env is not None and r == 0:
                old_rates.append(sweep_rate(old_env, samples, Path(tmp) / f"old{r}.csv"))
    new = statistics.median(new_rates)
    print(f"sweep of {samples * 24} simulations ({samples} samples x 3 gaits x 8 environments) "
          f"on {os.cpu_count()} processes, whole command (this tree: median of 2)")
    line = f"  this tree: {new:7.1f} simulations/s"
    if old_rates:
        old = statistics.median(old_rates)
        line += f"   numpy engine ({BASELINE}): {old:7.1f} simulations/s   ratio {new / old:.1f}x"
    print(line)
    full, every = FULL / new, SWEEP_ALL / new
    print(f"  projected paper study ({FULL} simulations): {full:.0f} s; all of `make sweep` "
          f"({SWEEP_ALL} simulations, before the report): {every:.0f} s "
          f"(target 120 s: {'meets' if every <= 120 else 'MISSES'}, ratio {every / 120:.2f})")


if __name__ == "__main__":
    main()
