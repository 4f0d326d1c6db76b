#!/usr/bin/env bash
# CI step for the benchmark harness (issue 9): every suite at smoke size into a temporary folder
# (the committed bench/results stay untouched); fails when a suite fails or any measurement
# ended in an error or crash (a time-out is reported, not a failure). Prints its time.
# Usage: scripts/bench_smoke.sh [BUILD_DIR]
set -euo pipefail
start=$(date +%s)
root=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$root/build}
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
status=0
"$root/scripts/bench.sh" all --size smoke --build "$build" --out "$out" || status=1
# OpenCV's PPF peer is not among the generalization suite's default methods (minutes per scene
# at full size): one small scene proves it still runs.
mkdir -p "$out/ppf"
"$root/scripts/bench.sh" generalization --size smoke --build "$build" --out "$out/ppf" \
  --methods ppf --seeds 31 || status=1
if grep -Eq '"status": "(failed|error)|not built' "$out/ppf/generalization.json" 2>/dev/null; then
  echo "bench_smoke: the ppf peer failed or is not built" >&2
  status=1
fi
for s in real real_bunny real_bunny_6_10 paper_table1 paper_table2 ablation generalization components; do
  if [ ! -s "$out/$s.json" ] || [ ! -s "$out/$s.md" ]; then
    echo "bench_smoke: suite $s wrote no report" >&2
    status=1
  elif grep -Eq '"status": "(failed|error)' "$out/$s.json"; then
    echo "bench_smoke: suite $s has failed measurements:" >&2
    grep -E '"status": "(failed|error)' "$out/$s.json" >&2
    status=1
  fi
done
echo "bench_smoke: $( [ $status -eq 0 ] && echo passed || echo FAILED ) in $(( $(date +%s) - start )) s" >&2
exit $status
