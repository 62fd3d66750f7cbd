#!/usr/bin/env bash
# Mutation testing (make mutants): bash scripts/mutants.sh [GROUP ...]
# GROUP: physics energy gait bag recover study (default: all). Slow (minutes to an hour a
# group on this machine, the physics group the longest: docs/mutation.md); not part of make test. Runs niced, one test child at
# a time, in scratch copies under $MUTANTS_DIR (default /tmp/snake-mutants): the work tree is
# never mutated. Results: runs/mutants/<group>.json (counts, survivors); docs/mutation.md has
# the scores and the reasons for the equivalent mutants.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
# shellcheck disable=SC1091
source "$ROOT/scripts/env.sh"
exec nice -n "${NICE:-19}" python "$ROOT/scripts/mutants.py" "$@"
