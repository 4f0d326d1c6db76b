#!/usr/bin/env bash
# CI regression pass of the fuzz targets (issue 10): builds them (clang, ASan+UBSan+libFuzzer, in
# $PCL_SPINREC_FUZZ_BUILD, default build-fuzz/), replays every committed crash input in
# test/fuzz/regressions/<target>/, then fuzzes each target for $PCL_SPINREC_FUZZ_SECONDS
# (default 20) on its corpus. Exits non-zero on any crash, hang, leak or OOM; prints the time.
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${PCL_SPINREC_FUZZ_BUILD:-$here/build-fuzz}
jobs=${PCL_SPINREC_JOBS:-$(nproc)}
seconds=${PCL_SPINREC_FUZZ_SECONDS:-20}
targets=(fuzz_mesh_load fuzz_cloud_load fuzz_scan_load fuzz_e57_load fuzz_scene_json
         fuzz_resample fuzz_spin_image fuzz_recognizer)
start=$(date +%s)
step() { echo "=== [fuzz_ci.sh $(( $(date +%s) - start ))s] $*" >&2; }

step "configure + build ($build)"
"$here/scripts/fuzz_configure.sh" "$build"
cmake --build "$build" -j "$jobs" --target "${targets[@]}" pcl_spinrec_fuzz_seeds
built=$(( $(date +%s) - start ))

export ASAN_OPTIONS=${ASAN_OPTIONS:-abort_on_error=1:detect_leaks=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
for target in "${targets[@]}"; do
  regressions=$here/test/fuzz/regressions/$target
  if [ -d "$regressions" ] && [ -n "$(ls -A "$regressions")" ]; then
    step "$target: replaying $(ls "$regressions" | wc -l) regression inputs"
    # Files (not folders) as arguments: libFuzzer runs each once and stops at the first failure.
    "$build/test/fuzz/$target" -timeout=10 -rss_limit_mb=2048 "$regressions"/* 2>&1 |
      tail -n 3 >&2
    [ "${PIPESTATUS[0]}" -eq 0 ] || { echo "fuzz_ci.sh: $target regression failed" >&2; exit 1; }
  fi
  step "$target: fuzzing ${seconds}s"
  log=$build/fuzz_ci_$target.log
  if ! PCL_SPINREC_FUZZ_BUILD=$build "$here/scripts/fuzz.sh" "$target" "$seconds" >"$log" 2>&1
  then
    tail -n 60 "$log" >&2
    echo "fuzz_ci.sh: $target found a failure; input in $build/artifacts/$target/" >&2
    exit 1
  fi
  grep -E "stat::number_of_executed_units|Done [0-9]+ runs" "$log" | tail -n 2 >&2 || true
done
step "done: build ${built}s, total $(( $(date +%s) - start ))s"
