#!/usr/bin/env bash
# Benchmarks (run on demand, never part of the tests): offline engine, sweep throughput, and
# the ROS graph's overhead per control step. Each prints its figures and the target ratio.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"
# shellcheck disable=SC1091
source "$ROOT/scripts/env.sh"
for bench in bench/bench_offline.py bench/bench_sweep.py bench/bench_graph.py; do
    if [[ -f $bench ]]; then
        echo "== $bench"
        python "$bench"
    fi
done
