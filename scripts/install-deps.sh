#!/usr/bin/env bash
# Installs the Debian 12 packages that mixedloop needs to build, test and benchmark.
# Run as root (or through sudo). Does nothing when everything is already installed.
set -euo pipefail
packages=(
  build-essential cmake ninja-build pkg-config
  ccache                 # compiler cache: a rebuild (or CI on the same machine) reuses objects
  libeigen3-dev          # linear algebra, the core's only dependency
  nlohmann-json3-dev     # JSON run configurations
  liburdfdom-dev         # URDF robots
  libtinyxml2-dev        # the URDF+ <loop> elements that urdfdom ignores
  libcli11-dev           # mlrobot's command line
  catch2                 # tests
  liborocos-kdl-dev      # tests only: independent Newton-Euler reference
  libbenchmark-dev       # benchmarks
  valgrind               # benchmarks: instruction counts
  python3-venv           # the Python package's virtual environment (scripts/test.sh)
  python3-dev            # the Python package: headers of its extension module
  clang                  # scripts/fuzz.sh: libFuzzer harnesses need clang (-fsanitize=fuzzer)
  libclang-rt-14-dev     # scripts/fuzz.sh: clang's libFuzzer, ASan and UBSan runtimes
  chromium               # tests only: the HTML report in headless Chromium (tests/python/test_report.py)
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  exit 0
fi
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
$SUDO apt-get update -qq
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
