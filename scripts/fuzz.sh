#!/usr/bin/env bash
# Fuzzes the parsers of untrusted input with libFuzzer (tests/fuzz/): the JSON scene loader, the
# .procsdf importer and the custom GLSL parser, each for SECONDS (default 60) from its seed corpus.
#   scripts/fuzz.sh [SECONDS] [TARGET...]     TARGET: scene, procsdf, custom (default: all three)
# Builds procsdf_core and the targets with clang, ASan, UBSan and libFuzzer in build-san/ (see
# scripts/configure-sanitized.sh). Each target works on a copy of tests/fuzz/corpus/<target>/ kept in
# the build folder, so the repository is not modified and a later local run goes on from what the
# last one found. Exits non-zero when any target finds a crash, a sanitizer report, a leak, a
# timeout (-timeout=5 s per input) or an input that takes over 2 GiB, and prints the reproducer's path.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
seconds="${1:-60}"
shift || true
targets=("$@")
[ ${#targets[@]} -eq 0 ] && targets=(scene procsdf custom)

build="$(bash "$root/scripts/configure-sanitized.sh")"
binary_of() {
  case "$1" in
    scene) echo fuzz_scene_loader ;;
    procsdf) echo fuzz_procsdf_import ;;
    custom) echo fuzz_custom_glsl ;;
    *) echo "fuzz.sh: unknown target '$1' (scene, procsdf or custom)" >&2; exit 2 ;;
  esac
}
binaries=()
for t in "${targets[@]}"; do binaries+=("$(binary_of "$t")"); done
# Only core and the targets: nothing that links Vulkan or glslang is built here.
cmake --build "$build" -j"$(nproc)" --target "${binaries[@]}"

# A UBSan report aborts (everything is built with -fno-sanitize-recover) with its stack.
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
failed=()
for t in "${targets[@]}"; do
  bin="$build/tests/fuzz/$(binary_of "$t")"
  work="$build/fuzz-work/$t"
  mkdir -p "$work/corpus" "$work/artifacts"
  cp "$root/tests/fuzz/corpus/$t/"* "$work/corpus/"
  rm -f "$work/artifacts/"*
  echo "fuzz: $t for ${seconds}s ($(ls "$work/corpus" | wc -l) inputs in $work/corpus)"
  status=0
  "$bin" -max_total_time="$seconds" -timeout=5 -rss_limit_mb=2048 -print_final_stats=1 \
         -dict="$root/tests/fuzz/$t.dict" -artifact_prefix="$work/artifacts/" "$work/corpus" \
         >"$work/log.txt" 2>&1 || status=$?
  grep -E "^(stat::number_of_executed_units|stat::peak_rss_mb)" "$work/log.txt" | sed 's/^/  /' || true
  if [ "$status" -ne 0 ] || [ -n "$(ls -A "$work/artifacts")" ]; then
    echo "fuzz: $t FAILED (exit $status); the end of $work/log.txt:" >&2
    tail -n 60 "$work/log.txt" >&2
    for a in "$work/artifacts/"*; do
      [ -e "$a" ] && echo "fuzz: reproducer $a (run: $bin $a)" >&2
    done
    failed+=("$t")
  fi
done

if [ ${#failed[@]} -ne 0 ]; then
  echo "fuzz: findings in ${failed[*]}; keep each reproducer in tests/data/fuzz_regressions/ once fixed" >&2
  exit 1
fi
echo "fuzz: no findings in ${targets[*]} (${seconds}s each)"
