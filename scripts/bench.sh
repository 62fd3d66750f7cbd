#!/usr/bin/env bash
# Benchmarks (run on demand, never part of the tests): offline engine, the planar and 3D
# engines side by side (bench_engines), sweep throughput, and
# the ROS graph's overhead per control step (and its messaging floor, bench_three_hop). Each
# prints its figures (the first three with the target ratio).
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"
# shellcheck disable=SC1091
source "$ROOT/scripts/env.sh"
for bench in bench/bench_offline.py bench/bench_engines.py bench/bench_sweep.py bench/bench_graph.py \
        bench/bench_three_hop.py; do
    if [[ -f $bench ]]; then
        echo "== $bench"
        python "$bench"
    fi
done
