#!/usr/bin/env bash
# The sanitizer run: builds the library, mlrobot and a chosen set of tests with AddressSanitizer
# and UndefinedBehaviorSanitizer (build-asan; gcc, or CXX), and runs those tests with leak
# detection on. Any sanitizer report fails the test that shows it (UBSan does not recover).
#
# The tests are those that cover what reads files and runs the step loop, where untrusted input
# arrives: the CLI and its exit codes (test_cli, test_cli_sweep), every file of data/invalid
# through mlrobot (test_invalid_inputs) and every bad URDF (test_urdf_cli: urdfdom's leak shows
# there), the JSON and URDF readers (test_config_json, test_urdf_loader), the tables (test_tables), the sweep's thread pool (test_sweep), the loop
# closure (test_loop_closure), the joints of several variables (test_multi_axis_joints) and the fuzz regressions and seeds (test_fuzz_regressions). Building
# every test file under the sanitizers does not fit CI's time on 2 cores; SANITIZE_TESTS="..."
# names another set. BUILD_DIR (build-asan), JOBS (nproc) for the build.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD
build=${BUILD_DIR:-build-asan}
tests=(${SANITIZE_TESTS:-cli/test_cli cli/test_cli_sweep cli/test_invalid_inputs io/test_config_json
       urdf/test_urdf_cli urdf/test_urdf_loader io/test_tables io/test_sweep core/test_loop_closure
       fuzz/test_fuzz_regressions cli/test_output_options cli/test_trajectory core/test_multi_axis_joints})
launcher=()
if command -v ccache >/dev/null; then
  export CCACHE_BASEDIR=${CCACHE_BASEDIR:-$PWD}
  launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
fi
flags="-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined"
# -O1 -g without NDEBUG: the library's and Eigen's assertions stay on.
cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g" -DCMAKE_CXX_FLAGS="$flags" \
  -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=address,undefined" -DMIXEDLOOP_BUILD_BENCH=OFF \
  -DMIXEDLOOP_INSTALL=OFF "${launcher[@]}" >/dev/null
targets=(mlrobot)
regex=""
for t in "${tests[@]}"; do
  targets+=("${t#*/}")
  regex+="${regex:+|}${t}"
done
cmake --build "$build" -j "${JOBS:-$(nproc)}" --target "${targets[@]}"

# Leak detection on, with no suppression: the URDF reader's own pass refuses what urdfdom leaks on
# (a cycle of joints) before urdfdom sees it. The tests' mlrobot processes inherit these settings.
export ASAN_OPTIONS="detect_leaks=1:abort_on_error=0:strict_string_checks=1:detect_stack_use_after_return=1${ASAN_OPTIONS:+:$ASAN_OPTIONS}"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1${UBSAN_OPTIONS:+:$UBSAN_OPTIONS}"
ctest --test-dir "$build" --output-on-failure -j "${JOBS:-$(nproc)}" -R "^(${regex})\$"
