#!/usr/bin/env bash
# Runs benchmark suites of issue 9 and writes bench/results/<suite>.{json,md} (+ PNG plots when
# gnuplot is installed). Usage: scripts/bench.sh SUITE|all [--size smoke|full] [--build DIR]
#   [--out DIR] [--runs N] [--threads T] [--timeout S] [--budget S] [--peer-timeout S]
#   [--methods ours,cg_hough,cg_gc,fpfh,ppf] [--seeds 1,2,...] [--variant JSON] (generalization
#   only) [--from-json F]
# Suites: paper_table1 paper_table2 ablation real real_bunny real_bunny_6_10 generalization
# components (the bunny scans 1-5 and 6-10; generalization: 60 generated scenes, tuning and
# evaluation split, include/pcl_spinrec/simulation/benchmark_scenes.h). Full size: each suite is
# capped at --budget seconds (default 590; generalization 5400)
# and each measurement at --timeout (default 300, the peers' too); what does not fit is
# reported as a time-out or "not run", never shrunk. Builds the targets it needs in
# the build folder (default: build, configured like CI).
set -euo pipefail
start=$(date +%s)
root=$(cd "$(dirname "$0")/.." && pwd)
if [ $# -lt 1 ]; then
  sed -n 2,13p "$0" >&2
  exit 2
fi
suite=$1
shift
size=smoke build="$root/build" out="$root/bench/results"
extra=()
while [ $# -gt 0 ]; do
  case $1 in
    --size) size=$2; shift 2 ;;
    --build) build=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    --runs|--threads|--timeout|--budget|--peer-timeout|--methods|--seeds|--from-json|--variant) extra+=("$1" "$2"); shift 2 ;;
    *) echo "bench.sh: unknown option '$1'" >&2; exit 2 ;;
  esac
done
case $size in smoke|full) ;; *) echo "bench.sh: --size must be smoke or full, got '$size'" >&2; exit 2 ;; esac
all=(real real_bunny real_bunny_6_10 paper_table1 paper_table2 ablation generalization components)
if [ "$suite" = all ]; then suites=("${all[@]}"); else suites=("$suite"); fi
for s in "${suites[@]}"; do
  case " ${all[*]} " in *" $s "*) ;; *) echo "bench.sh: unknown suite '$s' (${all[*]} or all)" >&2; exit 2 ;; esac
done

if [ ! -f "$build/CMakeCache.txt" ]; then
  CI=1 cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release -DPCL_SPINREC_BUILD_TESTS=OFF \
    -DPCL_SPINREC_BUILD_BENCHMARKS=ON -DPCL_SPINREC_DATA_DIR="${PCL_SPINREC_DATA_DIR:-/work/shared/data}"
fi
targets=(pcl_spinrec_bench)
case " ${suites[*]} " in *" components "*) targets+=(bench_spin_image bench_fast_marching bench_recognition) ;; esac
cmake --build "$build" -j2 --target "${targets[@]}" >&2

mkdir -p "$out"
status=0
for s in "${suites[@]}"; do
  echo "bench.sh: suite $s ($size)" >&2
  if ! "$build/bench/harness/pcl_spinrec_bench" --suite "$s" --size "$size" --out "$out" \
      --gbench-dir "$build/bench" "${extra[@]}"; then
    status=1
    continue
  fi
  if command -v gnuplot >/dev/null; then
    "$root/scripts/bench_plots.sh" "$out" "$s" || status=1
  else
    echo "bench.sh: gnuplot not installed (scripts/install_deps.sh): no plots" >&2
  fi
done
if [ "$suite" = all ] && [ "$size" = full ] && [ "$out" = "$root/bench/results" ]; then
  "$root/scripts/bench_docs.sh" "$out" "$root/docs/results.md" || status=1
fi
echo "bench.sh: ${suites[*]} ($size) took $(( $(date +%s) - start )) s, exit $status" >&2
exit $status
