#!/usr/bin/env bash
# CPU time of `mlrobot run` on the thesis robot (the configuration of mixedloop_bench_cli: 1e5
# fine steps, inertial data and gravity added, every table), written as CSV and as .npy, and as
# .npy without the self-checks (solver.checks 0); the runs alternate, REPEATS of each.
#
#   bench/time_formats.sh [BUILD_DIR] [STEPS] [REPEATS]      (default build, 100000, 5)
# Prints one line per run: format, user s, system s, wall s, bytes written.
set -euo pipefail
build=${1:-build}
steps=${2:-100000}
repeats=${3:-5}
exe="$build/mlrobot"
[[ -x $exe ]] || { echo "no $exe: build the mlrobot target" >&2; exit 2; }
src=$(cd "$(dirname "$0")/.." && pwd)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
python3 "$src/bench/python/format_configs.py" "$src/data/kulkarni1985/config.json" "$tmp" "$steps"
for ((i = 0; i < repeats; ++i)); do
  for name in csv npy npy-nochecks; do
    /usr/bin/time -f "%U %S %e" -o "$tmp/time" "$exe" run "$tmp/$name.json" >/dev/null
    printf '%-13s %s %s\n' "$name" "$(cat "$tmp/time")" "$(du -sb "$tmp/$name" | cut -f1)"
  done
done
