#!/usr/bin/env bash
# Configures the libFuzzer build (clang, ASan+UBSan+libFuzzer; test/fuzz/README.md) in BUILD
# unless it is configured already. Used by scripts/fuzz.sh and scripts/fuzz_ci.sh.
#   scripts/fuzz_configure.sh BUILD
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${1:?usage: scripts/fuzz_configure.sh BUILD}
[ -f "$build/CMakeCache.txt" ] && exit 0
# OSS-Fuzz's choice: -O1 with line tables (stack traces with lines, a fraction of -g's time).
flags="-O1 -gline-tables-only -DNDEBUG"
# Warnings are not errors here: the -Werror gate is the GCC build's, clang's warning set differs.
env -u CI CC=clang CXX=clang++ cmake -S "$here" -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="$flags" -DCMAKE_C_FLAGS_RELWITHDEBINFO="$flags" \
  -DPCL_SPINREC_BUILD_FUZZERS=ON -DPCL_SPINREC_BUILD_TESTS=OFF -DPCL_SPINREC_BUILD_APPS=OFF \
  >"$build.configure.log" 2>&1 || { cat "$build.configure.log" >&2; exit 1; }
