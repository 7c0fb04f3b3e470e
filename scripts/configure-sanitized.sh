#!/usr/bin/env bash
# Configures the sanitizer build, build-san/ (or $PROCSDF_SAN_BUILD_DIR), and prints its path:
# clang, every target under AddressSanitizer and UndefinedBehaviorSanitizer (PROCSDF_SANITIZE), the
# libFuzzer targets (PROCSDF_FUZZ), -O1 with line tables only (stacks name file and line; the build
# takes a third of a Debug one). scripts/test-sanitizers.sh builds it all and runs the suite;
# scripts/fuzz.sh builds core and the fuzzers from the same folder, so CI compiles core once.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${PROCSDF_SAN_BUILD_DIR:-$root/build-san}"
bash "$root/scripts/setup.sh" >&2  # clang and libclang-rt-14-dev: the sanitizer runtimes, libFuzzer
flags="-O1 -gline-tables-only"
cmake -S "$root" -B "$build" -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ \
      -DCMAKE_BUILD_TYPE=Debug -DCMAKE_C_FLAGS_DEBUG="$flags" -DCMAKE_CXX_FLAGS_DEBUG="$flags" \
      -DPROCSDF_SANITIZE=ON -DPROCSDF_FUZZ=ON >/dev/null
echo "$build"
