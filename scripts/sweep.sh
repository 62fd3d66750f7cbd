#!/usr/bin/env bash
# The paper's study (sec V.D): 1,500 random (omega, alpha) samples x 3 gaits x 8 environments,
# then Pareto fronts, crossings and docs/results.md with its figures. Two smaller sweeps give
# the evidence on where we differ: log-uniform omega samples (density at low speed), and
# sidewinding / sinus-lifting under the other end-link conventions. A third compares Coulomb
# friction with the paper's viscous law (fewer samples: a Coulomb run costs about a thousand
# viscous ones).
#   make sweep            full study into runs/sweep/ (each table resumes if interrupted)
#   make sweep QUICK=1    a small version into runs/sweep-quick/, in under two minutes
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"
# shellcheck disable=SC1091
source "$ROOT/scripts/env.sh"

# Coulomb friction (docs/results.md, "Coulomb friction: does the qualitative picture hold?"):
# log-uniform omega samples under Coulomb friction at its converged default (the set-valued
# step, epsilon = 0, at CONVERGED_STEPS_PER_PERIOD: snake_model.fields.run_integrator), the
# low-friction environments (a, c, e, g: clow samples from omega clo) and the high-friction
# ones (b, d, f, h: chigh samples from omega chi) apart, and the viscous law on the same
# samples. How far the fast regularised path is from the limit: ceps_n samples of (a, c, e, g)
# and ceps_hn of (f, h) at the limit (coulomb-limit.csv) and under RK4 at slip speeds ceps and
# ceps_fine (coulomb-epsilon.csv; ceps_fine 1e-4 is the graph's simulator node's default).
# The full study has half the Coulomb samples of the earlier regularised tables (30 and 8, not
# 60 and 16): a set-valued run costs 2-6 s of CPU (docs/benchmarks.md, 2026-12-24).
if [[ "${QUICK:-0}" == "1" ]]; then
    out=runs/sweep-quick samples=60 dense=12 variant=20
    clow=3 clo=5 chigh=2 chi=10 ceps=3e-3 ceps_n=2 ceps_fine=1e-3 ceps_hn=1 ceps_hlo=20
    report="$ROOT/runs/sweep-quick/results.md" figures="$ROOT/runs/sweep-quick/figures"
else
    out=runs/sweep samples=1500 dense=200 variant=300
    clow=30 clo=0.5 chigh=8 chi=2 ceps=1e-3 ceps_n=5 ceps_fine=1e-4 ceps_hn=2 ceps_hlo=10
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
coulomb() { sweep --omega-log --friction coulomb "$@"; }
coulomb --out "$out/coulomb.csv" --samples "$clow" --omega-range "$clo" 50 --envs a,c,e,g
coulomb --out "$out/coulomb-high.csv" --samples "$chigh" --omega-range "$chi" 50 --envs b,d,f,h
sweep --out "$out/coulomb-viscous.csv" --samples "$clow" --omega-log --omega-range "$clo" 50
sweep --out "$out/coulomb-viscous-high.csv" --samples "$chigh" --omega-log \
    --omega-range "$chi" 50 --envs b,d,f,h
coulomb --out "$out/coulomb-limit.csv" --samples "$ceps_n" --omega-range "$chi" 50 \
    --envs a,c,e,g
coulomb --out "$out/coulomb-limit.csv" --samples "$ceps_hn" --omega-range "$ceps_hlo" 50 \
    --envs f,h
for e in "$ceps_fine" "$ceps"; do
    coulomb --out "$out/coulomb-epsilon.csv" --samples "$ceps_n" --omega-range "$chi" 50 \
        --envs a,c,e,g --slip-speed "$e" --integrator rk4
    coulomb --out "$out/coulomb-epsilon.csv" --samples "$ceps_hn" --omega-range "$ceps_hlo" 50 \
        --envs f,h --slip-speed "$e" --integrator rk4
done
python -m snake_study.cli.report "$out/paper.csv" "$report" "$figures" \
    --dense "$out/dense.csv" --end-links "zero=$out/end-links-zero.csv" \
    "single=$out/end-links-single.csv" --coulomb "$out/coulomb.csv" "$out/coulomb-high.csv" \
    --coulomb-viscous "$out/coulomb-viscous.csv" "$out/coulomb-viscous-high.csv" \
    --coulomb-epsilon "$out/coulomb-limit.csv" "$out/coulomb-epsilon.csv"
echo "[sweep] $(( $(date +%s) - start )) s in all; tables in $out/"
echo "[sweep] report: $report (figures in $figures)"
