#!/usr/bin/env bash
# make demo: the check case (sidewinding, alpha 1.0, omega 5 rad/s, environment f) through the
# lockstep ROS 2 graph on a private graph, into runs/<timestamp>/ (bag, summary.json, plot), with
# the offline `simulate` figures beside the graph's.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"
# shellcheck disable=SC1091
source "$ROOT/scripts/env.sh" || { echo "[demo] scripts/env.sh failed (see above)" >&2; exit 1; }
export ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST

mkdir -p "$ROOT/runs"
# a folder of its own, even for two demos started in the same second
RUN="$(mktemp -d "$ROOT/runs/$(date +%Y%m%d-%H%M%S)-XXXXXX")"
echo "[demo] check case through the lockstep graph -> $RUN"
python -m snake_bringup.launcher --gait sidewinding --alpha 1.0 --omega 5.0 --env f \
    --run-dir "$RUN" --json >"$RUN/launch.json" || { echo "[demo] graph run failed" >&2; exit 1; }

python - "$RUN/summary.json" <<'PY'
import json, sys
from snake_model.engine.simulation import Case, simulate
s = json.load(open(sys.argv[1]))
ref = simulate(Case('sidewinding', 1.0, 5.0, s['c_xo'], s['c_yo'])).summary()
print(f"{'':14}{'graph':>14}{'offline':>14}{'rel. diff':>12}")
for key, unit in (('speed', 'm/s'), ('efficiency', 'm/J'), ('E_yaw', 'J'), ('E_pitch', 'J')):
    g, o = s[key], ref[key]
    print(f"{key + ' [' + unit + ']':14}{g:14.6g}{o:14.6g}{(g / o - 1) * 100:+11.3f}%")
print(f"t_end {s['t_end']:.9f} s, {s['steps']} control steps, fallback steps "
      f"{s['fallback_steps']}, wall {s['wall_time']:.2f} s "
      f"(stepping {s['wall_time_steps']:.2f} s)")
PY

python -m snake_study.cli.analyze --plot "$RUN/bag" --out "$RUN" \
    || echo "[demo] note: analyze --plot failed (see above)"
echo "[demo] files: $RUN/summary.json  $RUN/bag  $RUN/logs/"
ls "$RUN"
