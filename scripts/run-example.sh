#!/usr/bin/env bash
# Installs what is missing, builds mlrobot and runs the thesis example (or the configuration given).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
build=${BUILD_DIR:-build}
cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release
cmake --build "$build" -j "$(nproc)" --target mlrobot
config=${1:-data/kulkarni1985/config.json}
out=${2:-out}
"$build/mlrobot" run "$config" -o "$out"
echo "tables written to $out/"
