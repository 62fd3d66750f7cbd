#!/usr/bin/env bash
# The validity study of the 3D counterpart: the gaits through the planar engine and
# the MuJoCo model over a grid of omega, alpha, lift height and friction law, into
# docs/validity.md with its figures (snake_mujoco.validity_report).
#   make validity            the full grid (280 3D points; minutes on 2 cores) -> docs/validity.md
#   make validity QUICK=1    a small grid (36 points) -> runs/validity-quick/validity.md
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"
# shellcheck disable=SC1091
source "$ROOT/scripts/env.sh"

if [[ "${QUICK:-0}" == "1" ]]; then
    out="$ROOT/runs/validity-quick"
    python -m snake_mujoco.validity_report --quick --out "$out/validity.md" \
        --figures "$out/figures" --table "$out/validity.csv"
else
    python -m snake_mujoco.validity_report --out docs/validity.md \
        --figures docs/figures --table runs/validity/validity.csv
fi
