#!/usr/bin/env bash
# The test command (README, .ci/run): installs what is missing, then
#   1. Release build of everything (library, apps, tests, benchmarks), ctest, and every
#      benchmark suite at smoke size (scripts/bench_smoke.sh),
#   2. the test suite but its slow whole-pipeline tests again in a clang AddressSanitizer +
#      UndefinedBehaviorSanitizer build (warnings are errors there too),
#      with the fuzz targets' committed crash inputs and seed corpus replayed in it (ctest
#      FuzzReplay.*, test/fuzz/replay_main.cpp; fuzzing itself is scripts/fuzz.sh and
#      scripts/fuzz_ci.sh, in a clang build: 6 minutes of CI for 10 s per target, dropped),
#   3. ThreadSanitizer on the multi-threaded core tests (scripts/tsan.sh, clang + libomp/Archer),
#   4. a clang-format check of the whole tree,
#   5. an outside CMake project built against the installed package (find_package).
# Exits non-zero on the first failure.
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$here"
jobs=${PCL_SPINREC_JOBS:-$(nproc)}
data_dir=${PCL_SPINREC_DATA_DIR:-$here/../shared/data}
start=$(date +%s)
step() { echo; echo "=== [test.sh $(( $(date +%s) - start ))s] $*" >&2; }

step "dependencies"
"$here/scripts/install_deps.sh"

# LLVM's linker (Debian lld): the 80-odd executables of a build link in about 15 s instead of
# about 110 s with GNU ld (measured on the Release build, 2 cores). The compilers stay GCC and
# clang; a user's own build may link with any linker.
lld=(-DCMAKE_EXE_LINKER_FLAGS=-fuse-ld=lld -DCMAKE_SHARED_LINKER_FLAGS=-fuse-ld=lld
  -DCMAKE_MODULE_LINKER_FLAGS=-fuse-ld=lld)

step "Release build (build/)"
# With MPI: pcl_spinrec_campaign's test runs mpirun -np 3 on this machine (test_campaign).
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DPCL_SPINREC_BUILD_TESTS=ON \
  -DPCL_SPINREC_BUILD_BENCHMARKS=ON -DPCL_SPINREC_WITH_MPI=ON -DPCL_SPINREC_DATA_DIR="$data_dir" \
  "${lld[@]}"
cmake --build build -j "$jobs"
step "ctest (Release)"
# Tests run $jobs at a time, each with OpenMP threads of its own: passive waiting keeps idle
# OpenMP threads from spinning on the cores another test is using.
export OMP_WAIT_POLICY=${OMP_WAIT_POLICY:-passive}
(cd build && ctest --output-on-failure -j "$jobs" --timeout 600)

step "benchmark suites at smoke size (scripts/bench_smoke.sh build)"
# Every suite of issue 9 on its smallest inputs, into a temporary folder: proves the harness,
# the peers and the Google Benchmark binaries still run (times here mean nothing).
"$here/scripts/bench_smoke.sh" "$here/build"

step "ASan+UBSan build (build-asan/, clang)"
# clang: the second compiler's -Wall -Wextra -Wpedantic -Werror gate (CI sets -Werror), and its
# sanitizer build compiles faster (639 compile CPU-seconds, against 918 for GCC's as measured
# in an earlier session; in a CI rehearsal this build took 318 s against GCC's 545 s, its ctest
# 174 s against 211 s). OpenMP:
# clang's libomp (Debian libomp-14-dev), which also serves the distro PCL's libgomp calls
# through its GOMP interface.
# -O1 -g1 (line tables for the reports' stack traces): half the compile time of -O2 -g.
# PCL_SPINREC_FULL_SUITE=OFF: without the tests labelled slow (whole-pipeline runs on real and
# simulated scenes, 80% of this job's test time when it ran them: 20 minutes of CI together),
# the compile-only proofs and the examples. The Release job above runs all of them.
CC=clang CXX=clang++ cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DPCL_SPINREC_SANITIZE=ON \
  -DPCL_SPINREC_FULL_SUITE=OFF \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" -DCMAKE_C_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" \
  -DPCL_SPINREC_BUILD_TESTS=ON -DPCL_SPINREC_BUILD_BENCHMARKS=OFF -DPCL_SPINREC_DATA_DIR="$data_dir" \
  "${lld[@]}"
cmake --build build-asan -j "$jobs"
step "ctest (ASan+UBSan)"
# detect_leaks=0: PCL/VTK/OpenMP runtimes keep process-lifetime allocations.
# Left out here, run in the Release job: six whole-pipeline tests that sit in executables of
# fast tests (so not labelled slow) and took 25-47 s each under ASan, 210 of its 500 test
# seconds; the recognizer's other whole runs (SpinImageRecognition.AlignsTheModelIntoTheScene,
# the parts list's, the apps') still run under ASan.
asan_skip='^(SpinImageRecognition\.RefinementEndsWithTheRecognizersLastStage'
asan_skip+='|BenchmarkScenes\.EveryScenePlacesItsSplitsObjectsAsTheIssueSays'
asan_skip+='|PartsList\.ModelsOfOneDShareTheSceneAndFindWhatTheyFindAlone'
asan_skip+='|PlanarFilterInRecognizer\.SameInstanceWithAndWithoutTheFilter'
asan_skip+='|RecognizerReal\.FindsTheMilkCartonOnceAtIdentity'
asan_skip+='|ModelNormalAveraging\.ExtraPassesFollowTheRoughnessRatio)$'
(cd build-asan && ASAN_OPTIONS=detect_leaks=0:abort_on_error=1 \
  UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
  ctest --output-on-failure -j "$jobs" --timeout 1200 -E "$asan_skip")

step "ThreadSanitizer (build-tsan/, scripts/tsan.sh)"
PCL_SPINREC_TSAN_BUILD="$here/build-tsan" PCL_SPINREC_DATA_DIR="$data_dir" "$here/scripts/tsan.sh"

step "clang-format check"
mapfile -t sources < <(git ls-files '*.h' '*.hpp' '*.cpp' '*.cc')
if [ ${#sources[@]} -gt 0 ]; then
  clang-format --dry-run -Werror "${sources[@]}"
fi
echo "clang-format: ${#sources[@]} files clean" >&2

step "install + outside consumer project (find_package(pcl_spinrec))"
rm -rf build/install build/consumer
cmake --install build --prefix "$here/build/install" >/dev/null
cmake -S test/consumer -B build/consumer -DCMAKE_PREFIX_PATH="$here/build/install"
cmake --build build/consumer -j "$jobs"
LD_LIBRARY_PATH="$here/build/install/lib:${LD_LIBRARY_PATH:-}" build/consumer/spinrec_consumer

step "all checks passed in $(( $(date +%s) - start ))s"
