#!/usr/bin/env bash
# Beyond the paper: each gait's front in each environment by multi-objective search
# within a budget of simulations, against random sampling (the paper's study table), and the
# lifting-pattern family searched jointly with (omega, alpha); then docs/optimization.md.
#   make optimize           full: budget 150 per gait x env, patterns 300 per env, against
#                           runs/sweep/paper.csv (1,500 random samples; run here if missing)
#   make optimize QUICK=1   small budgets into runs/optimize-quick/, in about two minutes
# Every table resumes if interrupted. OPT_SEEDS, OPT_WORKERS override the seeds and workers;
# OPT_SAMPLES the random baseline's size (its own table, runs/optimize/random-N.csv, unless 1500).
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"
# shellcheck disable=SC1091
source "$ROOT/scripts/env.sh"

# chosen by measurement (README, "Choosing the optimiser"): the gaits' fronts by the hybrid
# (optuna's MOTPE, then bisection of the front's gaps), beside plain MOTPE (optuna) for
# comparison; the lifting patterns by MOTPE (the hybrid was not measured there)
methods="hybrid optuna" pmethod=optuna
if [[ "${QUICK:-0}" == "1" ]]; then
    out=runs/optimize-quick budget=8 pbudget=20 samples=24 seeds="${OPT_SEEDS:-0}"
    range=(--omega-range 1 50) compare=""
    report="$out/optimization.md" figures="$out/figures" random="$out/random.csv"
else
    out=runs/optimize budget=150 pbudget=300 samples="${OPT_SAMPLES:-1500}"
    seeds="${OPT_SEEDS:-0 1 2}" range=() compare="sidewinding:f sinus_lifting:h"
    report="$ROOT/docs/optimization.md" figures="$ROOT/docs/figures" random=runs/sweep/paper.csv
    [[ "$samples" == 1500 ]] || random="$out/random-$samples.csv"
fi
workers=(); [[ -n "${OPT_WORKERS:-}" ]] && workers=(--workers "$OPT_WORKERS")
mkdir -p "$out"
start=$(date +%s)
opt() { python -m snake_study.cli.optimize --no-progress "${workers[@]}" "${range[@]}" "$@"; }

# the random baseline: the paper's study (same command, seed and table as make sweep)
python -m snake_study.cli.sweep --seed 2026 --out "$random" --samples "$samples" \
    --no-progress "${workers[@]}" "${range[@]}"
echo "[optimize] random baseline $random: $(( $(date +%s) - start )) s"
for method in $methods; do
    for seed in $seeds; do  # one call per seed: every gait x environment on one executor
        opt --out "$out" --gait lateral_undulation,sidewinding,sinus_lifting \
            --env a,b,c,d,e,f,g,h --method "$method" --budget "$budget" --seed "$seed"
    done
done
opt --out "$out" --gait pattern --env a,b,c,d,e,f,g,h --method "$pmethod" --budget "$pbudget" \
    --seed 0
python -c "import pymoo" 2>/dev/null || { compare=""; echo "[optimize] pymoo not installed: \
no library comparison (pip install pymoo==0.6.2)"; }
for ge in $compare; do  # the other library, where the choice was measured
    for seed in $seeds; do
        opt --out "$out/${ge%:*}-${ge#*:}-pymoo-$seed.csv" --gait "${ge%:*}" --env "${ge#*:}" \
            --method pymoo --budget "$budget" --seed "$seed"
    done
done
echo "[optimize] searches: $(( $(date +%s) - start )) s"
python -m snake_study.cli.optimize_report "$report" "$figures" "$random" "$out"/*-*-*-*.csv
echo "[optimize] $(( $(date +%s) - start )) s in all; tables in $out/; report $report"
