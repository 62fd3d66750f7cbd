#!/usr/bin/env bash
# The paper's study (sec V.D): 1,500 random (omega, alpha) samples x 3 gaits x 8 environments,
# then Pareto fronts, crossings and docs/results.md with its figures. Two smaller sweeps give
# the evidence on where we differ: log-uniform omega samples (density at low speed), and
# sidewinding / sinus-lifting under the other end-link conventions.
#   make sweep            full study into runs/sweep/ (each table resumes if interrupted)
#   make sweep QUICK=1    a small version into runs/sweep-quick/, in under two minutes
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"
# shellcheck disable=SC1091
source "$ROOT/scripts/env.sh"

if [[ "${QUICK:-0}" == "1" ]]; then
    out=runs/sweep-quick samples=60 dense=12 variant=20
    report="$ROOT/runs/sweep-quick/results.md" figures="$ROOT/runs/sweep-quick/figures"
else
    out=runs/sweep samples=1500 dense=200 variant=300
    report="$ROOT/docs/results.md" figures="$ROOT/docs/figures"
fi
mkdir -p "$out" "$figures"
sweep() { python -m snake_study.cli.sweep --seed 2026 "$@"; }

start=$(date +%s)
sweep --out "$out/paper.csv" --samples "$samples"
echo "[sweep] paper study: $(( $(date +%s) - start )) s (this run)"
sweep --out "$out/dense.csv" --samples "$dense" --omega-log --omega-range 0.02 50
for conv in zero single; do
    sweep --out "$out/end-links-$conv.csv" --samples "$variant" \
        --gaits sidewinding,sinus_lifting --end-links "$conv"
done
python -m snake_study.cli.report "$out/paper.csv" "$report" "$figures" \
    --dense "$out/dense.csv" --end-links "zero=$out/end-links-zero.csv" \
    "single=$out/end-links-single.csv"
echo "[sweep] $(( $(date +%s) - start )) s in all; tables in $out/"
echo "[sweep] report: $report (figures in $figures)"
