#!/usr/bin/env bash
# The test suite under AddressSanitizer and UndefinedBehaviorSanitizer, in build-asan/ (or
# $PROCSDF_ASAN_BUILD_DIR). Not yet part of CI: a Debug build with sanitizers takes about 9
# minutes on 2 cores, the tests about 3.
# - vptr checking is off: glslang is built without RTTI, so its classes have no typeinfo to check.
# - Leak detection is off: Mesa's driver keeps allocations to process exit.
# - The bench, Xvfb and install tests are left out: they only drive the same code through the
#   command line, slower.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${PROCSDF_ASAN_BUILD_DIR:-$root/build-asan}"
bash "$root/scripts/setup.sh"
flags="-fsanitize=address,undefined -fno-sanitize=vptr -fno-omit-frame-pointer -O1"
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Debug -DCMAKE_CXX_FLAGS="$flags" \
      -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=address,undefined" >/dev/null
cmake --build "$build" -j"$(nproc)"
export ASAN_OPTIONS=detect_leaks=0 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
export MESA_SHADER_CACHE_DISABLE=true
cd "$build"
ctest --output-on-failure -j"$(nproc)" --timeout 900 -E "bench|Xvfb|installed"
