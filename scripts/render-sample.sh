#!/usr/bin/env bash
# Set-up and the main job in one: installs the Debian packages, builds the procsdf command, and
# renders samples/scenes/default.json to default.png on the default Vulkan device (lavapipe
# when there is no GPU). Arguments replace the scene and output: render-sample.sh SCENE OUT.png
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${PROCSDF_BUILD_DIR:-$root/build}"
bash "$root/scripts/build.sh" --target procsdf
scene="${1:-$root/samples/scenes/default.json}"
out="${2:-default.png}"
"$build/viewer/procsdf" render "$scene" -o "$out"
