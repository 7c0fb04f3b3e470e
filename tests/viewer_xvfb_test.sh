#!/usr/bin/env bash
# The viewer end to end under Xvfb (issue 5): start `procsdf view` on a copy of the default scene,
# wait until it reports N samples, screenshot its window (ImageMagick `import`) and compare it with
# `procsdf render` of the same scene at the same samples; then edit the file while it runs:
#   1. a parameter (the ball's radius): "parameters updated", no recompile, the window changed;
#   2. the structure (a second ball): shown at once by the generic program (built, and kept
#      warm, once the first image is up), then exactly one "recompiled": its own kernel;
#   3. invalid JSON: the viewer stays alive, logs the error with file:line, shows it in the title;
#   4. the fix: "recovered", and no further recompile (same structure as before the error).
# Then SIGTERM, which the viewer handles like Q: it must exit 0 (no validation errors).
# Last, a viewer started on a broken file opens its window anyway, with the error in its title,
# and waits: the fix starts it, and its window matches procsdf render.
#
# Tolerance of the screenshot comparison: both programs take the same samples (same seed, sample
# indices 0..N-1, same kernel), so they differ only in float summation order (the viewer adds
# samples in passes of its own size) and in GPU versus CPU sRGB encoding (pow): each below one
# 8-bit level. Allowed: peak 2/255 (0.0079), mean 0.5/255 (0.002) — far below the noise of 16 spp,
# so a wrong exposure, channel order or stale frame fails. lavapipe gave 0 and 0.
#
# usage: viewer_xvfb_test.sh PROCSDF SCENE WORKDIR
# Exits 77 (ctest SKIP_RETURN_CODE) only when Xvfb or ImageMagick is not installed. Every wait is
# bounded, and the viewer and Xvfb are killed on every way out.
set -u

procsdf="$1"
source_scene="$2"
work="$3"
samples=16
width=160
height=120

for tool in Xvfb import convert compare xwininfo xdotool; do
  if ! command -v "$tool" >/dev/null 2>&1; then
    echo "SKIP: $tool is not installed (scripts/setup.sh installs xvfb, imagemagick, x11-utils, xdotool)"
    exit 77
  fi
done

rm -rf "$work"
mkdir -p "$work"
log="$work/viewer.log"
scene="$work/scene.json"
xvfb_pid=""
viewer_pid=""
start_ns=$(date +%s%N)

cleanup() {
  [ -n "$viewer_pid" ] && kill -KILL "$viewer_pid" 2>/dev/null
  [ -n "$xvfb_pid" ] && kill -TERM "$xvfb_pid" 2>/dev/null
  wait 2>/dev/null
}
trap cleanup EXIT

fail() {
  echo "FAIL: $*"
  echo "---- viewer log ----"
  cat "$log" 2>/dev/null
  exit 1
}

elapsed_ms() { echo $((($(date +%s%N) - start_ns) / 1000000)); }

# Xvfb picks a free display itself and writes its number to fd 3: no race with other tests.
Xvfb -displayfd 3 -screen 0 320x240x24 -nolisten tcp 3>"$work/display" >"$work/xvfb.log" 2>&1 &
xvfb_pid=$!
for _ in $(seq 100); do
  [ -s "$work/display" ] && break
  sleep 0.1
done
[ -s "$work/display" ] || fail "Xvfb did not start within 10 s: $(cat "$work/xvfb.log")"
export DISPLAY=":$(head -n1 "$work/display")"

# count PATTERN: lines of the log matching the extended regex.
count() { grep -cE "$1" "$log" 2>/dev/null || true; }

# wait_for PATTERN N SECONDS: until the log has N matching lines; fails early if the viewer dies.
wait_for() {
  local deadline=$((SECONDS + $3))
  while [ "$(count "$1")" -lt "$2" ]; do
    kill -0 "$viewer_pid" 2>/dev/null || fail "the viewer exited while waiting for '$1'"
    [ "$SECONDS" -ge "$deadline" ] && fail "no '$1' (x$2) within $3 s"
    sleep 0.1
  done
}

# wait_after FIRST THEN SECONDS: until a line matching THEN follows the first line matching FIRST.
wait_after() {
  local deadline=$((SECONDS + $3))
  while ! sed -n "/$1/,\$p" "$log" 2>/dev/null | grep -qE "$2"; do
    kill -0 "$viewer_pid" 2>/dev/null || fail "the viewer exited while waiting for '$2' after '$1'"
    [ "$SECONDS" -ge "$deadline" ] && fail "no '$2' after '$1' within $3 s"
    sleep 0.1
  done
}

window_id() {
  xwininfo -root -tree | grep -m1 '"procsdf view' | awk '{print $1}'
}

# shot OUT: the window's contents as a PNG.
shot() {
  local id
  id=$(window_id)
  [ -n "$id" ] || fail "no procsdf window on $DISPLAY"
  import -window "$id" "$1" 2>/dev/null || fail "import could not capture window $id"
}

# metric NAME A B: ImageMagick's normalised metric (0..1) between two images.
metric() {
  compare -metric "$1" "$2" "$3" null: 2>&1 | sed -n 's/.*(\([0-9.e+-]*\)).*/\1/p'
}

less_than() { awk -v a="$1" -v b="$2" 'BEGIN { exit !(a < b) }'; }

# title_shows PATTERN: waits up to 3 s for the window's title to match PATTERN (grep).
title_shows() {
  for _ in $(seq 30); do
    xwininfo -root -tree | grep '"procsdf view' | grep -q "$1" && return 0
    sleep 0.1
  done
  return 1
}

# window_matches OUT REFERENCE: screenshots the window into OUT until it matches REFERENCE within
# the tolerance above (presentation may land a moment after vkQueuePresentKHR returns, in mailbox
# mode: retried briefly); leaves the last figures in $pae and $mae.
window_matches() {
  for _ in $(seq 20); do
    shot "$1"
    pae=$(metric PAE "$1" "$2")
    mae=$(metric MAE "$1" "$2")
    if [ -n "$pae" ] && less_than "$pae" 0.0079 && less_than "$mae" 0.002; then return 0; fi
    sleep 0.2
  done
  return 1
}

cp "$source_scene" "$scene"
"$procsdf" view "$scene" --width $width --height $height --max-samples $samples --validation \
  2>"$log" &
viewer_pid=$!

wait_for "reached $samples samples" 1 30
wait_for "generic program ready in [0-9]+ ms" 1 30
"$procsdf" render "$scene" -o "$work/reference.png" --width $width --height $height \
  --samples $samples --quiet 2>>"$work/render.log" || fail "procsdf render failed: $(cat "$work/render.log")"

window_matches "$work/window-1.png" "$work/reference.png" ||
  fail "window differs from procsdf render: peak $pae, mean $mae (allowed 0.0079, 0.002)"
echo "screenshot matches procsdf render: peak $pae, mean $mae"

# 1. A parameter edit. Written to a temporary and renamed, as editors do, so no half file is read.
sed 's/"radius": 0.6/"radius": 0.35/' "$scene" >"$work/edit.json" && mv "$work/edit.json" "$scene"
wait_for "parameters updated" 1 10
wait_for "reached $samples samples" 2 30
[ "$(count 'recompiled|structure changed')" -eq 0 ] || fail "a parameter edit recompiled"
# Two pipelines: the scene's own kernel and the generic program.
grep "reached $samples samples" "$log" | tail -n1 | grep -q "(pipelines 2)" ||
  fail "a parameter edit built a new pipeline"
changed=""
for _ in $(seq 20); do
  shot "$work/window-2.png"
  mae=$(metric MAE "$work/window-1.png" "$work/window-2.png")
  if [ -n "$mae" ] && less_than 0.005 "$mae"; then changed=1; break; fi
  sleep 0.2
done
[ -n "$changed" ] || fail "the window did not change after the parameter edit (mean difference $mae)"
echo "parameter edit: updated without a recompile; window changed by $mae"

# 2. A structural edit: a second ball (a node and an object added).
cat >"$work/edit.json" <<'EOF'
{
  "procsdf": 1,
  "camera": { "position": [0, 1.2, 4.5], "target": [0, 0.6, 0], "up": [0, 1, 0], "fov_y": 40 },
  "world": { "sky_top": [0.5, 0.7, 1.0], "sky_bottom": [1, 1, 1], "sky_strength": 1 },
  "render": { "width": 640, "height": 480, "samples": 64, "max_bounces": 8,
              "max_steps": 256, "max_distance": 100, "seed": 1 },
  "materials": {
    "clay":   { "type": "diffuse", "color": [0.8, 0.3, 0.2] },
    "ground": { "type": "diffuse", "color": [0.6, 0.6, 0.6] }
  },
  "nodes": {
    "ball":       { "type": "sphere", "radius": 0.35 },
    "lifted":     { "type": "translate", "input": "ball", "offset": [0, 0.6, 0] },
    "ball2":      { "type": "sphere", "radius": 0.3 },
    "lifted2":    { "type": "translate", "input": "ball2", "offset": [0.9, 0.3, 0] },
    "floor":      { "type": "plane", "normal": [0, 1, 0], "offset": 0 },
    "sphere_obj": { "type": "object", "input": "lifted", "material": "clay" },
    "ball2_obj":  { "type": "object", "input": "lifted2", "material": "clay" },
    "floor_obj":  { "type": "object", "input": "floor", "material": "ground" }
  },
  "objects": ["sphere_obj", "ball2_obj", "floor_obj"]
}
EOF
cp "$work/edit.json" "$work/structural.json"
mv "$work/edit.json" "$scene"
wait_for "showing it with the generic program" 1 10
wait_for "recompiled in [0-9]+ ms" 1 30
wait_after "recompiled in" "reached $samples samples" 30
[ "$(count 'recompiled in')" -eq 1 ] || fail "expected one recompile, got $(count 'recompiled in')"
sed -n '/recompiled in/,$p' "$log" | grep -m1 "reached $samples samples" | grep -q "(pipelines 3)" ||
  fail "the structural edit should have built exactly one new pipeline"
echo "structural edit: $(grep -m1 'showing it with the generic program' "$log" | sed 's/^view: //')"
echo "structural edit: $(grep -m1 'recompiled in' "$log" | sed 's/^view: //')"

# 3. Invalid JSON (the comma after the camera block removed): an error with file:line, viewer alive.
sed '3s/},$/}/' "$work/structural.json" >"$work/edit.json"
mv "$work/edit.json" "$scene"
wait_for "error: .*scene\.json:[0-9]+:" 1 10
sleep 0.5
kill -0 "$viewer_pid" 2>/dev/null || fail "the viewer died on invalid JSON"
title_shows "ERROR .*scene.json:[0-9]*:" ||
  fail "the window title does not show the error: $(xwininfo -root -tree | grep -m1 '"procsdf view')"
echo "invalid JSON: $(grep -m1 'error: ' "$log" | sed 's/^view: //')"

# 4. The fix: the structure as before the error, so it recovers without compiling.
cp "$work/structural.json" "$scene"
wait_for "recovered" 1 10
sleep 0.3
[ "$(count 'recompiled in')" -eq 1 ] || fail "recovering to the last good structure recompiled"
kill -0 "$viewer_pid" 2>/dev/null || fail "the viewer died after the fix"
echo "fixed: recovered"

# 5. Quit while a large structural edit compiles (2,000 spheres: past the generic program's
# reach, so the worker compiles the scene's own kernel, for far longer than this waits): the
# viewer ends within a second or two instead of waiting for the compile.
{
  sed -n '1,/"floor":/{/"floor":/!p}' "$work/structural.json"
  names=""
  for i in $(seq 0 1999); do
    printf '    "s%d": { "type": "sphere", "radius": 0.05 },\n' $i
    printf '    "t%d": { "type": "translate", "input": "s%d", "offset": [%d, %d, %d] },\n' $i $i $((i % 20 - 10)) $((i / 20 % 10)) $((-(i / 200)))
    names="$names${names:+, }\"t$i\""
  done
  printf '    "all": { "type": "union", "inputs": [%s] },\n' "$names"
  printf '    "all_obj": { "type": "object", "input": "all", "material": "clay" },\n'
  sed -n '/"floor":/,$p' "$work/structural.json" | sed 's/"objects": \[/"objects": ["all_obj", /'
} >"$work/edit.json"
compiled_before=$(count 'recompiled in')
mv "$work/edit.json" "$scene"
wait_for "structure changed; compiling in the background" 1 20
sleep 1
kill -TERM "$viewer_pid"
status=""
for _ in $(seq 30); do
  if ! kill -0 "$viewer_pid" 2>/dev/null; then
    wait "$viewer_pid"
    status=$?
    break
  fi
  sleep 0.1
done
[ -n "$status" ] || fail "the viewer did not stop within 3 s of SIGTERM while a structure compiled"
viewer_pid=""
[ "$status" -eq 0 ] || fail "the viewer exited with $status (validation errors?)"
# Whether the edit's compile was still running when the viewer ended is read from its log
# afterwards (no "recompiled in" since the edit): the viewer may see the signal only after a
# submission that waited for the compile's warm-up dispatch (the two share the queue), by when
# the compile may have finished.
if [ "$(count 'recompiled in')" -eq "$compiled_before" ]; then
  grep -q "quit while a program compiles" "$log" || fail "the viewer did not say it quit during the compile"
  echo "quit during a compile: ended at once"
else
  echo "quit during a compile: the 2,000-sphere structure had compiled before the viewer saw the signal; nothing to cut short"
fi

# 6. Started on a broken file (the comma after the camera block removed): the window opens with
# the error (file:line) in its title and waits; the fix starts the viewer as if it had been good.
log="$work/viewer-broken.log"
broken="$work/broken.json"
sed '3s/},$/}/' "$source_scene" >"$broken"
"$procsdf" view "$broken" --width $width --height $height --max-samples $samples --validation 2>"$log" &
viewer_pid=$!
wait_for "error: .*broken\.json:[0-9]+:" 1 10
wait_for "waiting for .*broken\.json to load" 1 10
title_shows "ERROR .*broken.json:[0-9]*:.*waiting for the fix" ||
  fail "the window of a broken scene does not show the error: $(xwininfo -root -tree | grep -m1 '"procsdf view')"
cp "$source_scene" "$work/fixed.json" && mv "$work/fixed.json" "$broken"
wait_for "recovered: .*broken\.json loads again" 1 10
wait_for "reached $samples samples" 1 30
window_matches "$work/window-fixed.png" "$work/reference.png" ||
  fail "the fixed scene's window differs from procsdf render: peak $pae, mean $mae"
# The title names the view and the exposure.
title_shows " - beauty - exposure +0.0" ||
  fail "the title does not name the view and exposure: $(xwininfo -root -tree | grep -m1 '"procsdf view')"
# The wheel moves the camera (the window changes); R puts it back where the file has it and starts
# the samples again, so the window matches the render again; V names the next view in the title.
xdotool mousemove --sync 80 60 click 4 click 4
wait_for "reached $samples samples" 2 30
shot "$work/window-zoomed.png"
mae=$(metric MAE "$work/window-zoomed.png" "$work/reference.png")
less_than 0.005 "$mae" || fail "two wheel steps did not move the camera (mean difference $mae)"
xdotool mousemove --sync 80 60 key r
wait_for "camera and samples reset to the scene's" 1 10
wait_for "reached $samples samples" 3 30
window_matches "$work/window-reset.png" "$work/reference.png" ||
  fail "after R the window differs from the scene's own view: peak $pae, mean $mae"
xdotool key v
title_shows " - normals - exposure +0.0" ||
  fail "after V the title does not name the normals view: $(xwininfo -root -tree | grep -m1 '"procsdf view')"
kill -TERM "$viewer_pid"
wait "$viewer_pid"
status=$?
viewer_pid=""
[ "$status" -eq 0 ] || fail "the viewer started on a broken file exited with $status"
echo "started on a broken file: waited with the error in its title; the fix started it; R put back the camera the wheel had moved (peak $pae, mean $mae); V named the normals view"
echo "PASS in $(elapsed_ms) ms"
