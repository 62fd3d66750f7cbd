#!/usr/bin/env bash
# Lint, then run every test suite of the repo:   bash scripts/test.sh [extra pytest args]
# (make test runs scripts/setup.sh first). Fails when pytest collects no test (exit 5).
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"
# shellcheck disable=SC1091
source "$ROOT/scripts/env.sh"

# Keep test ROS graphs on this machine; tests pick their own ROS_DOMAIN_ID.
export ROS_AUTOMATIC_DISCOVERY_RANGE="${ROS_AUTOMATIC_DISCOVERY_RANGE:-LOCALHOST}"

lint_paths=()
for d in ros2_ws/src tests bench scripts; do [[ -d $d ]] && lint_paths+=("$d"); done
echo "[test] ruff check ${lint_paths[*]}"
ruff check "${lint_paths[@]}"

test_dirs=()
for d in ros2_ws/src/*/test tests; do
    [[ -d $d ]] && test_dirs+=("$d")
done
if ((${#test_dirs[@]} == 0)); then
    echo "[test] FAIL: no test folder found" >&2
    exit 1
fi

echo "[test] pytest ${test_dirs[*]}"
set +e
python -m pytest -q --timeout="${PYTEST_TIMEOUT:-600}" "${test_dirs[@]}" "$@" </dev/null
rc=$?
set -e
if ((rc == 5)); then
    echo "[test] FAIL: pytest collected no tests" >&2
    exit 1
fi
exit "$rc"
