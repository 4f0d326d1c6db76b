#!/usr/bin/env bash
# The main job on the built-in demo: installs what is missing, builds Release into build/, and
# runs pcl_spinrec_recognize --demo (a simulated TLS scan of paper case 1; no input files
# needed), writing its outputs to build/demo/. Extra arguments go to the app.
# Exit status: 0 when the demo ran (whether or not instances were found: the app's table says
# which, and the app itself exits 1 for "none found"), non-zero when it could not run.
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$here"
"$here/scripts/install_deps.sh"
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j "$(nproc)" --target pcl_spinrec_recognize
status=0
build/apps/pcl_spinrec_recognize --demo --out build/demo "$@" || status=$?
if [ "$status" -eq 1 ]; then
  echo "demo.sh: the demo ran; the recognizer found no instance (see the table above)." >&2
  exit 0
fi
exit "$status"
