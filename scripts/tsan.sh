#!/usr/bin/env bash
# ThreadSanitizer run of the multi-threaded code (issue 10): builds the library and the test
# binaries that drive every `#pragma omp` region with clang -fsanitize=thread in
# $PCL_SPINREC_TSAN_BUILD (default build-tsan/) and runs them with 2 OpenMP threads.
#
# OpenMP: GCC's libgomp is not TSan-instrumented (its barriers look like races), so this build
# uses clang's libomp (Debian libomp-14-dev) with its Archer tool (libarcher.so), which tells
# TSan about OpenMP's synchronisation. The distro PCL is not instrumented: its own threads
# (NormalEstimationOMP, built against libgomp) are not checked, and its memory accesses are
# invisible to TSan. Exits non-zero on any report; prints the time taken.
#   scripts/tsan.sh [--all]
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${PCL_SPINREC_TSAN_BUILD:-$here/build-tsan}
jobs=${PCL_SPINREC_JOBS:-$(nproc)}
data_dir=${PCL_SPINREC_DATA_DIR:-$here/../shared/data}
archer=${PCL_SPINREC_ARCHER:-/usr/lib/llvm-14/lib/libarcher.so}
# One binary per threaded region. Default: the PCL-free core's tests (they need only the core
# library, a few minutes to build). `scripts/tsan.sh --all` adds the PCL adapter tests, which
# need the whole library under TSan (about 10 CPU-minutes more).
tests=(
  test_spin_image_core          # spin_image.cpp: computeSpinImages
  test_mesh_resampling_core     # mesh_resampling.cpp: components in parallel
  test_normal_averaging_core    # normal_averaging.cpp
  test_planar_regions_core      # planar_regions.cpp
  test_similarity               # similarity.cpp
  test_stacked_correspondences  # similarity.cpp, correspondences.cpp: the stacked pass
  test_grouping_verification    # grouping.cpp, correspondences.cpp, recognition.cpp
)
if [ "${1:-}" = "--all" ]; then
  tests+=(
    test_spin_image_mrr         # spin_image_mrr.hpp: SpinImageMRR::computeFeature
    test_sim_scan_simulator     # scan_simulator.cpp
    test_recognizer_real        # pipeline.cpp: averageSampleNormals (the whole chain)
  )
fi
start=$(date +%s)
step() { echo "=== [tsan.sh $(( $(date +%s) - start ))s] $*" >&2; }

if [ ! -f "$archer" ]; then
  echo "tsan.sh: $archer not found; install libomp-14-dev (clang's OpenMP runtime + Archer)" >&2
  exit 1
fi
step "configure + build ($build)"
if [ ! -f "$build/CMakeCache.txt" ]; then
  # Warnings are not errors here: the -Werror gate is the GCC build's.
  env -u CI CC=clang CXX=clang++ cmake -S "$here" -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DCMAKE_C_FLAGS="-fsanitize=thread" -DCMAKE_CXX_FLAGS="-fsanitize=thread" \
    -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -gline-tables-only -DNDEBUG" \
    -DCMAKE_C_FLAGS_RELWITHDEBINFO="-O1 -gline-tables-only -DNDEBUG" \
    -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=thread" -DCMAKE_SHARED_LINKER_FLAGS="-fsanitize=thread" \
    -DPCL_SPINREC_BUILD_TESTS=ON -DPCL_SPINREC_BUILD_APPS=OFF -DPCL_SPINREC_BUILD_BENCHMARKS=OFF \
    -DPCL_SPINREC_DATA_DIR="$data_dir" >"$build.configure.log" 2>&1 ||
    { cat "$build.configure.log" >&2; exit 1; }
fi
# Set before building: gtest_discover_tests runs each binary at build time.
export OMP_NUM_THREADS=2
export OMP_TOOL_LIBRARIES=$archer
# ignore_noninstrumented_modules: libomp itself is not instrumented (Archer asks for it).
export TSAN_OPTIONS=${TSAN_OPTIONS:-halt_on_error=1:second_deadlock_stack=1:ignore_noninstrumented_modules=1:suppressions=$here/test/tsan_suppressions.txt}
cmake --build "$build" -j "$jobs" --target "${tests[@]}"
built=$(( $(date +%s) - start ))

failed=0
for t in "${tests[@]}"; do
  bin=$(find "$build/test" -type f -name "$t" -perm -u+x | head -n 1)
  step "$t"
  log=$build/tsan_$t.log
  if ! "$bin" --gtest_brief=1 >"$log" 2>&1; then
    grep -E -A30 "WARNING: ThreadSanitizer|FAILED|Failure" "$log" | head -n 80 >&2
    failed=1
  fi
  grep -E "PASSED|FAILED" "$log" | tail -n 2 >&2 || true
done
step "done: build ${built}s, total $(( $(date +%s) - start ))s"
exit $failed
