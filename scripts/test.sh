#!/usr/bin/env bash
# Set-up and the whole test suite in one: installs the Debian packages, builds everything, and
# runs every test through ctest (doctest cases, glslangValidator checks of each template, and the
# command line), with the Vulkan validation layer on. Prints ctest's pass/fail summary.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${PROCSDF_BUILD_DIR:-$root/build}"
bash "$root/scripts/build.sh"
# Repeatable shader compiles: no Mesa disk cache between runs.
export MESA_SHADER_CACHE_DISABLE=true
cd "$build"
ctest --output-on-failure -j"$(nproc)" --timeout 600
