#!/usr/bin/env bash
# The same work as one mixedloop step of the thesis robot, done with Pinocchio: instructions
# (callgrind) and median times of both, in one run, on the same inputs.
#
#   bench/compare_pinocchio.sh [BUILD_DIR]      (default: build)
#
# Installs Pinocchio's PyPI wheel `pin` (C++ headers, libraries and CMake config inside) into a
# virtual environment BUILD_DIR/pinocchio/venv, configures the separate project bench/pinocchio
# (Eigen from the system; no -march=native) with the prefix that `python -m cmeel cmake` prints,
# checks that both pipelines give the same unknowns and efforts, then compares them.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
build=$(mkdir -p "${1:-build}" && cd "${1:-build}" && pwd)/pinocchio
venv=$build/venv
mkdir -p "$build"
if [[ ! -x $venv/bin/python ]]; then
  python3 -m venv "$venv"
fi
"$venv/bin/pip" install --quiet pin
prefix=$("$venv/bin/python" -m cmeel cmake 2>/dev/null)
echo "pinocchio: pin $("$venv/bin/pip" show pin 2>/dev/null | sed -n 's/^Version: //p') in $prefix"
gen=()
command -v ninja >/dev/null && gen=(-G Ninja)
cmake -S "$here/pinocchio" -B "$build/build" "${gen[@]}" -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_PREFIX_PATH="$prefix" >/dev/null
cmake --build "$build/build" -j2
exe=$build/build/pin_compare
export LD_LIBRARY_PATH="$prefix/lib${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}"
"$exe" check

if command -v valgrind >/dev/null; then
  n1=200 n2=2200
  count() {  # pipeline n -> instructions
    valgrind --tool=callgrind --callgrind-out-file=/dev/null "$exe" count "$1" "$2" 2>&1 >/dev/null |
      sed -n 's/.*Collected : \([0-9]*\).*/\1/p'
  }
  ml=$(( ($(count mixedloop $n2) - $(count mixedloop $n1)) / (n2 - n1) ))
  pn=$(( ($(count pinocchio $n2) - $(count pinocchio $n1)) / (n2 - n1) ))
  echo "instructions per step (callgrind): mixedloop $ml, pinocchio $pn, ratio mixedloop/pinocchio $(awk -v a=$ml -v b=$pn 'BEGIN { printf "%.3f", a / b }')"
else
  echo "valgrind not found: no instruction counts"
fi

"$exe" --benchmark_repetitions=10 --benchmark_report_aggregates_only=true \
  --benchmark_out="$build/times.json" --benchmark_out_format=json >/dev/null
python3 - "$build/times.json" <<'PY'
import json, sys
runs = json.load(open(sys.argv[1]))["benchmarks"]
med = {r["run_name"]: r["real_time"] for r in runs if r.get("aggregate_name") == "median"}
unit = next(r["time_unit"] for r in runs if r.get("aggregate_name") == "median")
a, b = med["BM_MixedloopStep"], med["BM_PinocchioStep"]
print(f"median time per step ({unit}, 10 repetitions): mixedloop {a:.1f}, pinocchio {b:.1f}, "
      f"ratio mixedloop/pinocchio {a / b:.3f}")
PY
