#!/usr/bin/env bash
# The paper's study (sec V.D): 1,500 random (omega, alpha) samples x 3 gaits x 8 environments,
# then Pareto fronts, crossings and docs/results.md with its figures.
#   make sweep            full study (resumes an interrupted run: runs/sweep/paper.csv)
#   make sweep QUICK=1    a small version (60 samples) into runs/sweep-quick/, in about a minute
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"
# shellcheck disable=SC1091
source "$ROOT/scripts/env.sh"

if [[ "${QUICK:-0}" == "1" ]]; then
    out=runs/sweep-quick samples=60 report="$ROOT/runs/sweep-quick/results.md"
    figures="$ROOT/runs/sweep-quick/figures"
else
    out=runs/sweep samples=1500 report="$ROOT/docs/results.md" figures="$ROOT/docs/figures"
fi
mkdir -p "$out" "$figures"
start=$(date +%s)
python -m snake_gait_controller.cli.sweep --out "$out/paper.csv" --samples "$samples" --seed 2026
echo "[sweep] $(( $(date +%s) - start )) s of simulation (this run)"
python -m snake_gait_controller.report "$out/paper.csv" "$report" "$figures"
python -m snake_gait_controller.cli.fronts "$out/paper.csv"
echo "[sweep] table: $out/paper.csv"
echo "[sweep] report: $report (figures in $figures)"
