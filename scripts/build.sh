#!/usr/bin/env bash
# Configures and builds procsdf into build/ (or $PROCSDF_BUILD_DIR), after installing what is
# missing. Extra arguments go to `cmake --build` (e.g. --target procsdf).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${PROCSDF_BUILD_DIR:-$root/build}"
bash "$root/scripts/setup.sh"
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo >/dev/null
cmake --build "$build" -j"$(nproc)" "$@"
