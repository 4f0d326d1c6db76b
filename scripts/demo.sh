#!/usr/bin/env bash
# The main job on the built-in demo: installs what is missing, builds Release into build/, and
# runs pcl_spinrec_recognize --demo (a simulated TLS scan of paper case 1; no input files
# needed), writing its outputs to build/demo/. Extra arguments go to the app.
# Exit status: the app's (0 instances found, 1 none found, 2 bad usage or input).
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$here"
"$here/scripts/install_deps.sh"
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j "$(nproc)" --target pcl_spinrec_recognize
exec build/apps/pcl_spinrec_recognize --demo --out build/demo "$@"
