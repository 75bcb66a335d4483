#!/usr/bin/env bash
# Builds the libFuzzer targets of fuzz/ with clang (ASan + UBSan, build-fuzz) and runs each for a
# fixed time on its seed corpus (the JSON and URDF files under data/ and tests/, the inputs of
# fuzz/regressions/ and what earlier runs added to build-fuzz/corpus/). Fails on any finding: a
# crash, a sanitizer report, a leak, an unexpected exception, a timeout or running out of memory;
# the input is then in build-fuzz/artifacts/TARGET/.
#
#   bash scripts/fuzz.sh [SECONDS]       # SECONDS per target (default $FUZZ_SECONDS, else 60)
#   FUZZ_SECONDS=3600 FUZZ_PARALLEL=1 bash scripts/fuzz.sh   # the long run (README "Sanitizers
#                                           # and fuzzing"): the targets at once, an hour each
#
# FUZZ_TARGETS="fuzz_urdf" runs only those; FUZZ_PARALLEL=1 runs them concurrently (each its own
# process and log) instead of one after the other; BUILD_DIR (build-fuzz), JOBS (nproc) for the
# build.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD
seconds=${1:-${FUZZ_SECONDS:-60}}
build=${BUILD_DIR:-build-fuzz}
targets=(${FUZZ_TARGETS:-fuzz_config_json fuzz_urdf fuzz_run})
cxx=${FUZZ_CXX:-$(command -v clang++ || command -v clang++-14 || true)}
if [ -z "$cxx" ]; then
  echo "fuzz.sh: clang++ not found (bash scripts/install-deps.sh installs clang and libclang-rt-14-dev)" >&2
  exit 1
fi
launcher=()
if command -v ccache >/dev/null; then
  export CCACHE_BASEDIR=${CCACHE_BASEDIR:-$PWD}
  launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
fi
# -O1 -g without NDEBUG: the library's and Eigen's assertions stay on.
cmake -S . -B "$build" -G Ninja -DCMAKE_CXX_COMPILER="$cxx" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g" -DMIXEDLOOP_BUILD_FUZZ=ON \
  -DMIXEDLOOP_BUILD_TESTS=OFF -DMIXEDLOOP_BUILD_APPS=OFF -DMIXEDLOOP_BUILD_BENCH=OFF \
  -DMIXEDLOOP_INSTALL=OFF "${launcher[@]}" >/dev/null
cmake --build "$build" -j "${JOBS:-$(nproc)}" --target "${targets[@]}"

# Seeds: every configuration for the JSON reader, every URDF for the URDF reader (data/invalid
# included); the numeric target starts from its fixed configuration (an empty input keeps every
# number). Copied afresh, so that a file removed from data/ leaves no stale seed.
seeds=$build/seeds
rm -rf "$seeds"
mkdir -p "$seeds/fuzz_config_json" "$seeds/fuzz_urdf" "$seeds/fuzz_run"
copy_seeds() {  # DIR FILES...: copies FILES into DIR, named by their path (a/b.json -> a_b.json)
  local dir=$1; shift
  for f in "$@"; do cp "$f" "$dir/$(echo "$f" | tr / _)"; done
}
copy_seeds "$seeds/fuzz_config_json" $(find data tests -name '*.json' | sort)
copy_seeds "$seeds/fuzz_urdf" $(find data tests -name '*.urdf' | sort)

# urdfdom leaks on a URDF with a cycle of joints (fuzz/lsan.supp names its frames); leak detection
# stays on for everything else.
export LSAN_OPTIONS="suppressions=$root/fuzz/lsan.supp:print_suppressions=0${LSAN_OPTIONS:+:$LSAN_OPTIONS}"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1${UBSAN_OPTIONS:+:$UBSAN_OPTIONS}"
# One target for $seconds; returns non-zero on a finding.
fuzz_one() {
  local t=$1
  local corpus=$build/corpus/$t artifacts=$build/artifacts/$t log=$build/$t.log
  mkdir -p "$corpus" "$artifacts" "fuzz/regressions/${t#fuzz_}"
  local dict=()
  [ -f "fuzz/${t#fuzz_}.dict" ] && dict=(-dict="fuzz/${t#fuzz_}.dict")
  # -max_len: above the largest seed (5.5 KB); the numeric target reads about 300 bytes, at full
  # length from the start (-len_control=0).
  local limits=(-max_len=8192)
  [ "$t" = fuzz_run ] && limits=(-max_len=1024 -len_control=0)
  echo "fuzz.sh: $t for ${seconds} s (log $log)"
  # -timeout 10 s and -rss_limit_mb 2048 per input.
  if "$build/fuzz/$t" -max_total_time="$seconds" "${limits[@]}" -timeout=10 -rss_limit_mb=2048 \
      -print_final_stats=1 -artifact_prefix="$artifacts/" "${dict[@]}" \
      "$corpus" "$seeds/$t" "fuzz/regressions/${t#fuzz_}" >"$log" 2>&1; then
    echo "fuzz.sh: $t: $(grep -E '^#[0-9]+[[:space:]]+DONE' "$log" | tail -1)"
  else
    echo "fuzz.sh: $t FAILED; the end of its log:" >&2
    tail -40 "$log" >&2
    return 1
  fi
}
failed=()
if [ "${FUZZ_PARALLEL:-0}" = 1 ]; then
  pids=()
  for t in "${targets[@]}"; do fuzz_one "$t" & pids+=($!); done
  for i in "${!targets[@]}"; do wait "${pids[$i]}" || failed+=("${targets[$i]}"); done
else
  for t in "${targets[@]}"; do fuzz_one "$t" || failed+=("$t"); done
fi
if [ ${#failed[@]} -gt 0 ]; then
  echo "fuzz.sh: findings in ${failed[*]} (inputs in $build/artifacts/)" >&2
  exit 1
fi
