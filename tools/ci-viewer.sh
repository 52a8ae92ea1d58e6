#!/usr/bin/env bash
# CI check for tessera-viewer: installs SDL2 and a virtual X server when missing, builds
# tessera-viewer and tessera-render in BUILD_DIR, and checks under xvfb-run that the viewer's
# screenshots equal tessera-render's images pixel for pixel (tests/viewer_test.sh).
# Usage: tools/ci-viewer.sh BUILD_DIR   (as root, or with sudo, when packages are missing)
set -euo pipefail
[ $# -eq 1 ] || { echo "usage: tools/ci-viewer.sh BUILD_DIR" >&2; exit 2; }
root=$(cd "$(dirname "$0")/.." && pwd)
build=$1
bash "$root/tools/install-deps.sh" viewer
# (Re)configure: a build directory made before libsdl2-dev was installed has no viewer target.
if [ -f "$build/CMakeCache.txt" ]; then
  cmake "$build" >/dev/null
else
  cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release >/dev/null
fi
cmake --build "$build" -j2 --target tessera-render tessera-viewer
shared=$(sed -n 's/^TESSERA_SHARED_DIR:PATH=//p' "$build/CMakeCache.txt")
bash "$root/tests/viewer_test.sh" "$build/samples/tessera-viewer" "$build/samples/tessera-render" "$shared"
