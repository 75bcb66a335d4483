#!/usr/bin/env bash
# Builds mixedloop with its tests and runs them, then the Python package's tests in a virtual
# environment (the README's test command). VENV names the environment (.venv by default), PYTHON
# the interpreter that makes it (python3).
set -euo pipefail
cd "$(dirname "$0")/.."
build=${BUILD_DIR:-build}
launcher=()
if command -v ccache >/dev/null; then
  # Paths below the checkout are hashed relative to it, so another clone reuses the objects.
  export CCACHE_BASEDIR=${CCACHE_BASEDIR:-$PWD}
  launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
  export CMAKE_CXX_COMPILER_LAUNCHER=ccache  # the packaging tests' own builds too
fi
cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release "${launcher[@]}"
cmake --build "$build" -j "$(nproc)"
ctest --test-dir "$build" --output-on-failure -j "$(nproc)"

# The Python package: pip install . into the virtual environment, then its pytest suite. The build
# requirements are installed first so that pip builds without an isolated environment (the build
# directory build-python and ccache are then reused from one run to the next).
venv=${VENV:-.venv}
if [ ! -x "$venv/bin/python" ]; then
  "${PYTHON:-python3}" -m venv "$venv"
fi
"$venv/bin/python" -m pip install -q "nanobind>=2.0" "scikit-build-core>=0.10" "numpy>=1.21"
"$venv/bin/python" -m pip install -q --no-build-isolation ".[test]"
case $build in /*) mlrobot=$build/mlrobot ;; *) mlrobot=$PWD/$build/mlrobot ;; esac
MLROBOT="$mlrobot" "$venv/bin/python" -m pytest tests/python -q
