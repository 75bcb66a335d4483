#!/usr/bin/env bash
# The same work as one mixedloop step of the thesis robot, done with Pinocchio twice (the direct
# pipeline, "naive", and the one an expert would write, "expert"): instructions (callgrind), heap
# allocations per step (memcheck) and median times of all, in one run, on the same inputs.
# "mixedloop-bare" is mixedloop's step without the points of interest and the dynamics self-checks.
#
#   bench/compare_pinocchio.sh [BUILD_DIR]      (default: build)
#
# Installs Pinocchio's PyPI wheel `pin` (C++ headers, libraries and CMake config inside) into a
# virtual environment BUILD_DIR/pinocchio/venv, configures the separate project bench/pinocchio
# (Eigen from the system; no -march=native) with the prefix that `python -m cmeel cmake` prints,
# checks that the pipelines give the same unknowns and efforts, then compares them.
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
  per_step() { echo $(( ($(count "$1" $n2) - $(count "$1" $n1)) / (n2 - n1) )); }
  ratio() { awk -v a="$1" -v b="$2" 'BEGIN { printf "%.3f", a / b }'; }
  ml=$(per_step mixedloop)
  bare=$(per_step mixedloop-bare)
  naive=$(per_step pinocchio)
  expert=$(per_step pinocchio-expert)
  echo "instructions per step (callgrind): mixedloop $ml, mixedloop-bare $bare, pinocchio naive $naive, pinocchio expert $expert"
  echo "ratios: mixedloop/expert $(ratio $ml $expert), mixedloop/naive $(ratio $ml $naive), mixedloop-bare/expert $(ratio $bare $expert)"
  allocs() {  # pipeline n -> heap allocations of the whole run
    valgrind --tool=memcheck "$exe" count "$1" "$2" 2>&1 >/dev/null |
      sed -n 's/.*total heap usage: \([0-9,]*\) allocs.*/\1/p' | tr -d ,
  }
  a1=100 a2=300
  heap() { awk -v a="$(allocs "$1" $a1)" -v b="$(allocs "$1" $a2)" -v n=$((a2 - a1)) 'BEGIN { printf "%g", (b - a) / n }'; }
  echo "heap allocations per step (memcheck): mixedloop $(heap mixedloop), pinocchio naive $(heap pinocchio), pinocchio expert $(heap pinocchio-expert)"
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
ml, bare = med["BM_MixedloopStep"], med["BM_MixedloopBareStep"]
naive, expert = med["BM_PinocchioStep"], med["BM_PinocchioExpertStep"]
print(f"median time per step ({unit}, 10 repetitions): mixedloop {ml:.1f}, mixedloop-bare {bare:.1f}, "
      f"pinocchio naive {naive:.1f}, pinocchio expert {expert:.1f}")
print(f"time ratios: mixedloop/expert {ml / expert:.3f}, mixedloop/naive {ml / naive:.3f}, "
      f"mixedloop-bare/expert {bare / expert:.3f}")
PY
