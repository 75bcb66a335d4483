#!/usr/bin/env bash
# Installs what is missing, builds mlrobot and runs the thesis example (or the configuration given).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
build=${BUILD_DIR:-build}
launcher=()
if command -v ccache >/dev/null; then
  # Paths below the checkout are hashed relative to it, so another clone reuses the objects.
  export CCACHE_BASEDIR=${CCACHE_BASEDIR:-$PWD}
  launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
fi
cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release "${launcher[@]}"
cmake --build "$build" -j "$(nproc)" --target mlrobot
config=${1:-data/kulkarni1985/config.json}
out=${2:-out}
"$build/mlrobot" run "$config" -o "$out"
echo "tables written to $out/"
