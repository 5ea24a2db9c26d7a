# Sourced by the end-to-end scripts (tests/e2e/NAME.sh) before anything else:
# strict mode, FRINGE and BUILD from the environment, the repository root as
# the working directory, a fresh work folder $build/e2e/NAME, and the helpers
# every script reports through (say, bad: which sets fail=1, elapsed).
set -euo pipefail
fringe=${FRINGE:?set FRINGE to the fringe binary}
build=${BUILD:?set BUILD to the build folder}
e2e_name=$(basename "$0" .sh)
root=$(cd "$(dirname "$0")/../.." && pwd)
cd "$root"
py=/usr/bin/python3
work=$build/e2e/$e2e_name
rm -rf "$work"
mkdir -p "$work"
fail=0
t0=$(date +%s.%N)
say() { printf '%s: %s\n' "$e2e_name" "$*"; }
bad() { printf '%s: FAIL: %s\n' "$e2e_name" "$*"; fail=1; }
# Seconds since the prologue ran, one decimal.
elapsed() { awk -v a="$t0" -v b="$(date +%s.%N)" 'BEGIN{printf "%.1f", b - a}'; }
