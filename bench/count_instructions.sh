#!/usr/bin/env bash
# Instructions per step of every stage of every benchmark case, from callgrind: each stage is run
# N1 and N2 times and the difference of the counts is divided by N2 - N1, so that the setup (model
# building, step 1 from the estimates) cancels out.
#
#   bench/count_instructions.sh [BUILD_DIR] [CASES...]     (default build, all cases)
set -euo pipefail
build=${1:-build}
shift || true
exe="$build/bench/mixedloop_count"
[[ -x $exe ]] || { echo "no $exe: configure with -DMIXEDLOOP_BUILD_BENCH=ON and build" >&2; exit 2; }
command -v valgrind >/dev/null || { echo "valgrind is needed" >&2; exit 2; }
cases=("$@")
[[ ${#cases[@]} -gt 0 ]] || cases=(thesis fourbar spatial chain100 chain300 chain1000)
stages=(step closure velocity acceleration tree dynamics)
steps() {  # case -> "N1 N2": fewer steps for the long chains (callgrind runs about 50x slower)
  case $1 in
    chain300) echo "50 250" ;;
    chain1000) echo "10 60" ;;
    *) echo "200 2200" ;;
  esac
}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
count() {  # case stage n -> instructions
  valgrind --tool=callgrind --callgrind-out-file="$tmp/cg" "$exe" "$1" "$2" "$3" >/dev/null 2>"$tmp/log"
  sed -n 's/.*Collected : \([0-9]*\).*/\1/p' "$tmp/log"
}
printf '%-10s %-13s %12s\n' case stage instr/step
for c in "${cases[@]}"; do
  read -r n1 n2 <<<"$(steps "$c")"
  for s in "${stages[@]}"; do
    a=$(count "$c" "$s" $n1)
    b=$(count "$c" "$s" $n2)
    printf '%-10s %-13s %12d\n' "$c" "$s" $(( (b - a) / (n2 - n1) ))
  done
done
