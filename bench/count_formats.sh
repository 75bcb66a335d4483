#!/usr/bin/env bash
# Instructions per step of the whole `mlrobot run` (callgrind) on the configurations of
# bench/time_formats.sh: CSV, .npy, and .npy without the self-checks. Each is run for N1 and N2
# steps and the difference is divided by N2 - N1, so that start-up and step 1 cancel out.
#
#   bench/count_formats.sh [BUILD_DIR] [N1] [N2]      (default build, 1000, 10000)
set -euo pipefail
build=${1:-build}
n1=${2:-1000}
n2=${3:-10000}
exe="$build/mlrobot"
[[ -x $exe ]] || { echo "no $exe: build the mlrobot target" >&2; exit 2; }
command -v valgrind >/dev/null || { echo "valgrind is needed" >&2; exit 2; }
src=$(cd "$(dirname "$0")/.." && pwd)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
mkdir -p "$tmp/$n1" "$tmp/$n2"
python3 "$src/bench/python/format_configs.py" "$src/data/kulkarni1985/config.json" "$tmp/$n1" "$n1"
python3 "$src/bench/python/format_configs.py" "$src/data/kulkarni1985/config.json" "$tmp/$n2" "$n2"
count() {  # config -> instructions
  valgrind --tool=callgrind --callgrind-out-file=/dev/null "$exe" run "$1" 2>&1 >/dev/null |
    sed -n 's/.*Collected : \([0-9]*\).*/\1/p'
}
printf '%-13s %12s\n' format instr/step
for name in csv npy npy-nochecks; do
  a=$(count "$tmp/$n1/$name.json")
  b=$(count "$tmp/$n2/$name.json")
  printf '%-13s %12d\n' "$name" $(( (b - a) / (n2 - n1) ))
done
