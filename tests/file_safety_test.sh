#!/usr/bin/env bash
# A user's files from the command line (docs/ROBUSTNESS.md, "Files"): every command refuses an
# output over one of its inputs before any work, naming both and leaving the input as it was;
# an unknown format or a missing folder is refused before the render; a write to a full disk
# (a link to /dev/full) fails with the system's reason and a non-zero exit; no command makes a
# folder it was not asked for.
# usage: file_safety_test.sh PROCSDF SOURCE_DIR WORKDIR
set -u
procsdf=$(realpath "$1") src=$(realpath "$2") work=$3
source "$(dirname "${BASH_SOURCE[0]}")/cli_test_lib.sh"
cli_test_begin "$work"

# Runs the command; it must exit non-zero, print every later argument's text, and leave the
# files listed in $keep byte for byte as they were.
refused() {
  local what=$1; shift
  local expect=("${@:2}")
  local failed_before=$failures
  local before=()
  for f in $keep; do before+=("$(sha256sum "$f" 2>/dev/null)"); done
  local out rc
  out=$(eval "$1" 2>&1)
  rc=$?
  [ $rc -ne 0 ] || fail "$what: exit 0"
  for e in "${expect[@]}"; do
    grep -qF -- "$e" <<<"$out" || fail "$what: no '$e' in: $out"
  done
  local i=0
  for f in $keep; do
    [ "$(sha256sum "$f" 2>/dev/null)" = "${before[$i]}" ] || fail "$what: $f changed"
    i=$((i + 1))
  done
  grep -q "samples in" <<<"$out" && fail "$what: it rendered before refusing"
  [ $failures -eq $failed_before ] && echo "ok: $what"
}

cp "$src/samples/scenes/default.json" scene.json
mkdir -p custom
cp "$src/samples/custom/custom_showcase.json" custom/
cp "$src"/samples/custom/*.glsl custom/
cp "$src/tests/data/procsdf-v1/test_checkbox_octahedron.procsdf" project.procsdf
small="--width 16 --height 12 --samples 1"  # not --quiet: a render that should have been refused would print its summary

# Outputs over inputs, for every command and input.
keep="scene.json"
refused "render --dump-shader over the scene" "\"$procsdf\" render scene.json --dump-shader scene.json" \
  "the shader (--dump-shader) would replace the scene 'scene.json'"
glsl=$(grep -o '"[a-z_]*\.glsl"' custom/custom_showcase.json | head -1 | tr -d '"')
keep="custom/$glsl"
refused "render --dump-shader over a custom file" \
  "\"$procsdf\" render custom/custom_showcase.json --dump-shader custom/$glsl" \
  "would replace the custom file 'custom/$glsl'"
ln -s scene.json scene-link.png
keep="scene.json"
refused "render -o a link to the scene" "\"$procsdf\" render scene.json -o scene-link.png $small" \
  "the image would replace the scene 'scene.json'"
refused "render -o and --dump-shader the same file" "\"$procsdf\" render scene.json -o same.png --dump-shader same.png" \
  "are the same file"
keep="project.procsdf"
refused "convert over the project" "\"$procsdf\" convert project.procsdf -o project.procsdf" \
  "project.procsdf" "expected a path ending in .json"
ln -s project.procsdf project-link.json
refused "convert -o a link to the project" "\"$procsdf\" convert project.procsdf -o project-link.json" \
  "the converted scene would replace the input 'project.procsdf'"
keep="scene.json"
refused "convert over the scene" "\"$procsdf\" convert scene.json -o scene.json" \
  "the converted scene would replace the input 'scene.json'"
# A converted scene's custom code may not land on the input's custom files either: a.json lists
# conv_custom/*.glsl, which converting it to conv.json would write.
"$procsdf" convert project.procsdf -o conv.json >/dev/null 2>&1 || fail "convert project.procsdf"
cp conv.json a.json
first_custom=$(ls conv_custom/*.glsl | head -1)
keep="$first_custom conv.json"
refused "convert's custom code over the input's" "\"$procsdf\" convert a.json -o conv.json" \
  "would replace the custom file '"
# Parts: merge over a part or a sidecar.
for i in 0 1; do
  "$procsdf" render scene.json --tile $i/2 -o part-$i.png $small 2>/dev/null || fail "render --tile $i/2"
done
keep="part-0.png part-1.png part-0.png.json"
refused "merge -o over a part" "\"$procsdf\" merge -o part-0.png part-*.png" "the merged image would replace part 1"
refused "merge -o over a sidecar" "\"$procsdf\" merge -o part-0.png.json part-*.png" "expected a path ending in .png, .hdr or .pfm"
ln -s part-1.png.json link.png
refused "merge -o a link to a sidecar" "\"$procsdf\" merge -o link.png part-*.png" "the sidecar of part 2"
# A render writing a part's sidecar over its scene (part image named after the scene).
cp scene.json tilescene.png.json
keep="tilescene.png.json"
refused "render --tile whose sidecar would replace the scene" \
  "\"$procsdf\" render tilescene.png.json --tile 0/2 -o tilescene.png $small" \
  "the part's sidecar would replace the scene"

# Checked before the work.
keep=""
refused "render -o out.jpg" "\"$procsdf\" render scene.json -o out.jpg" "expected a path ending in .png, .hdr or .pfm"
refused "render into a missing folder" "\"$procsdf\" render scene.json -o nowhere/out.png" \
  "its folder 'nowhere' does not exist"
[ -e nowhere ] && fail "render made the folder nowhere/"
refused "merge -o x.jpg" "\"$procsdf\" merge -o x.jpg part-*.png" "expected a path ending in .png, .hdr or .pfm"
refused "merge PNG parts into an HDR" "\"$procsdf\" merge -o x.hdr part-*.png" "merges from '.hdr' parts only"
[ -e x.hdr ] && fail "merge wrote x.hdr from PNG parts"
refused "bench --csv into a missing folder" "\"$procsdf\" bench --quick --csv $work/nonexistent/x.csv" \
  "its folder '$work/nonexistent' does not exist"
[ -e nonexistent ] && fail "bench made the folder nonexistent/"
mkdir -p suite
cp scene.json suite/scene.json
ln -s suite/scene.json suite-link.csv
keep="suite/scene.json"
refused "bench --csv over a scene of its suite" "\"$procsdf\" bench --quick --suite suite --csv suite-link.csv" \
  "the CSV would replace a file of the bench suite"
keep=""
refused "bench --csv x.txt" "\"$procsdf\" bench --quick --csv x.txt" "expected a path ending in .csv"

# A full disk: each kind of output through a link to /dev/full.
full() {
  local what=$1 cmd=$2
  local out rc failed_before=$failures
  out=$(eval "$cmd" 2>&1)
  rc=$?
  [ $rc -ne 0 ] || fail "$what to a full disk: exit 0"
  grep -qF "No space left on device" <<<"$out" || fail "$what to a full disk: no reason in: $out"
  [ $failures -eq $failed_before ] && echo "ok: $what to a full disk fails with its reason"
}
ln -sf /dev/full full.png
ln -sf /dev/full full.hdr
ln -sf /dev/full full.comp
ln -sf /dev/full full.json
full "render -o PNG" "\"$procsdf\" render scene.json -o full.png $small"
full "render -o HDR" "\"$procsdf\" render scene.json -o full.hdr $small"
full "render --dump-shader" "\"$procsdf\" render scene.json --dump-shader full.comp"
full "merge -o" "\"$procsdf\" merge -o full.png part-*.png"
full "convert -o" "\"$procsdf\" convert project.procsdf -o full.json"
ln -sf /dev/full sidecar.png.json
full "render --tile's sidecar" "\"$procsdf\" render scene.json --tile 0/2 -o sidecar.png $small"

cli_test_end "all file-safety checks passed"
