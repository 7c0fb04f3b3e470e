#!/usr/bin/env bash
# The test suite under AddressSanitizer and UndefinedBehaviorSanitizer, in build-san/ (see
# scripts/configure-sanitized.sh). CI runs it after scripts/test.sh. On 2 cores the build takes
# about 4 minutes and the tests about 5.
# - A sanitizer report fails its test: UBSan aborts (-fno-sanitize-recover), ASan always does.
# - Leak detection is on; LeakSanitizer reports only memory nothing points to at exit.
# - Mesa's shader cache is on, in build-san/mesa-cache: under ASan the driver's LLVM compiles
#   take three times as long, and many tests compile the same shader. It changes nothing our
#   code does. (scripts/test.sh keeps it off, so its compiles are repeatable.)
# - The bench, Xvfb and install tests are left out: they drive the same code through the command
#   line as other tests do, only slower.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="$(bash "$root/scripts/configure-sanitized.sh")"
cmake --build "$build" -j"$(nproc)"
export ASAN_OPTIONS="detect_leaks=1:abort_on_error=0" UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
# The Vulkan loader unloads the driver when the last instance goes, and LeakSanitizer, which looks
# at exit, then finds the driver's global allocations (Mesa 22.3.6-1+deb12u2's lavapipe: 128 bytes
# an instance) pointed to by nothing, since the memory that pointed to them is unmapped: even a
# C program that only creates and destroys an instance "leaks". Loading lavapipe with the process
# keeps it mapped, so what it still holds stays reachable and real leaks are still reported.
lavapipe=$(ls /usr/lib/*/libvulkan_lvp.so 2>/dev/null | head -1 || true)
if [ -n "$lavapipe" ]; then export LD_PRELOAD="$lavapipe${LD_PRELOAD:+:$LD_PRELOAD}"; fi
# tests/lsan.supp lists the few leaks that are glibc's own (each with its reason).
export LSAN_OPTIONS="suppressions=$root/tests/lsan.supp:print_suppressions=0"
export MESA_SHADER_CACHE_DIR="$build/mesa-cache"
unset MESA_SHADER_CACHE_DISABLE
cd "$build"
# Left out, as they drive code the rest covers, only slower here: the bench, the window, the
# install test, the Kubernetes example's twenty renders, and the CPU reference's scene-by-scene
# agreement with the renderer (its analytic cases run).
ctest --output-on-failure -j"$(nproc)" --timeout 900 -E "bench|Xvfb|installed|Kubernetes|agrees with the renderer"
