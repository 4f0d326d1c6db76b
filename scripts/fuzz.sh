#!/usr/bin/env bash
# Runs one libFuzzer target on its corpus for SECONDS:
#   scripts/fuzz.sh TARGET SECONDS [extra libFuzzer flags...]
# TARGET: fuzz_mesh_load fuzz_cloud_load fuzz_scan_load fuzz_e57_load fuzz_scene_json fuzz_resample
#         fuzz_spin_image fuzz_recognizer. The fuzz build (clang, ASan+UBSan+libFuzzer) is in
# $PCL_SPINREC_FUZZ_BUILD (default build-fuzz/, configured and built here when needed). The
# corpus grows in <build>/corpus/TARGET (seeded by pcl_spinrec_fuzz_seeds on first use; never
# committed); crashes go to <build>/artifacts/TARGET/. Exit status: libFuzzer's (0 = nothing
# found). Run long sessions under `nice -n 19`.
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
if [ $# -lt 2 ]; then
  echo "usage: $0 TARGET SECONDS [libFuzzer flags...]" >&2
  exit 2
fi
target=$1
seconds=$2
shift 2
case $target in
  fuzz_mesh_load | fuzz_cloud_load | fuzz_scan_load | fuzz_e57_load | fuzz_scene_json | \
    fuzz_resample | fuzz_spin_image | fuzz_recognizer) ;;
  *)
    echo "$0: unknown target '$target'" >&2
    exit 2
    ;;
esac
if ! [[ $seconds =~ ^[0-9]+$ ]] || [ "$seconds" -lt 1 ]; then
  echo "$0: SECONDS must be a positive integer, got '$seconds'" >&2
  exit 2
fi
build=${PCL_SPINREC_FUZZ_BUILD:-$here/build-fuzz}
jobs=${PCL_SPINREC_JOBS:-$(nproc)}

"$here/scripts/fuzz_configure.sh" "$build"
cmake --build "$build" -j "$jobs" --target "$target" pcl_spinrec_fuzz_seeds >&2

corpus=$build/corpus/$target
seeds=$build/seeds
if [ ! -d "$seeds/$target" ]; then
  "$build/test/fuzz/pcl_spinrec_fuzz_seeds" "$seeds"
fi
mkdir -p "$corpus" "$build/artifacts/$target"

# Leaks are checked (libFuzzer's per-input LSan); UBSan findings abort like ASan ones.
export ASAN_OPTIONS=${ASAN_OPTIONS:-abort_on_error=1:detect_leaks=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
export OMP_NUM_THREADS=${OMP_NUM_THREADS:-2}
# -timeout: one input taking more than 10 s is a hang; -rss_limit_mb: more than 2 GB is an OOM.
exec "$build/test/fuzz/$target" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 \
  -max_len=4096 -print_final_stats=1 -artifact_prefix="$build/artifacts/$target/" "$@" \
  "$corpus" "$seeds/$target"
