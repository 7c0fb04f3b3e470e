#!/usr/bin/env bash
# Ctrl-C during `procsdf render` (issue 7): a long render of a sample scene gets SIGINT after its
# first progress line; it must exit 130, say how many samples it wrote where, and leave a valid
# PNG of the requested size whose text metadata holds the same count.
# usage: interrupt_test.sh PROCSDF SCENE WORKDIR
set -u
procsdf=$1 scene=$2 work=$3
rm -rf "$work"
mkdir -p "$work"
out="$work/interrupted.png" log="$work/stderr.txt"
width=96 height=64 samples=1000000
fail() { echo "FAIL: $*"; echo "--- stderr of procsdf render:"; cat "$log"; exit 1; }

"$procsdf" render "$scene" -o "$out" --width $width --height $height --samples $samples --progress 2>"$log" &
pid=$!
for _ in $(seq 1200); do  # up to 120 s for the compile and the first pass
  grep -q "/$samples samples" "$log" 2>/dev/null && break
  kill -0 $pid 2>/dev/null || break
  sleep 0.1
done
grep -q "/$samples samples" "$log" || { kill -9 $pid 2>/dev/null; fail "no progress line"; }
kill -INT $pid
for _ in $(seq 600); do kill -0 $pid 2>/dev/null || break; sleep 0.1; done
if kill -0 $pid 2>/dev/null; then kill -9 $pid; fail "still running 60 s after SIGINT"; fi
wait $pid
rc=$?

[ $rc -eq 130 ] || fail "exit status $rc, expected 130"
line=$(grep -E "^interrupted after [0-9]+ of $samples samples, wrote " "$log") ||
  fail "no 'interrupted after N of $samples samples, wrote FILE' line"
[ "${line##*, wrote }" = "$out" ] || fail "the line names '${line##*, wrote }', not $out"
done_samples=$(echo "$line" | sed -E 's/^interrupted after ([0-9]+) of.*/\1/')
[ "$done_samples" -ge 1 ] || fail "interrupted after $done_samples samples, but a pass had been reported"
[ -f "$out" ] || fail "$out was not written"

# The PNG: signature, IHDR first with the size, then chunks whose lengths add up to the file,
# ending in IEND.
bytes() { od -An -v -tu1 -j "$2" -N "$3" "$1" | tr -s ' \n' ' ' | sed 's/^ //; s/ $//'; }
u32() { local b; read -r -a b <<<"$(bytes "$1" "$2" 4)"; echo $(( (b[0] << 24) | (b[1] << 16) | (b[2] << 8) | b[3] )); }
[ "$(bytes "$out" 0 8)" = "137 80 78 71 13 10 26 10" ] || fail "no PNG signature"
[ "$(head -c 16 "$out" | tail -c 4)" = "IHDR" ] || fail "the first chunk is not IHDR"
[ "$(u32 "$out" 16)" -eq $width ] && [ "$(u32 "$out" 20)" -eq $height ] ||
  fail "PNG is $(u32 "$out" 16)x$(u32 "$out" 20), expected ${width}x${height}"
size=$(stat -c %s "$out") at=8 last=
while [ $at -lt "$size" ]; do
  length=$(u32 "$out" $at)
  last=$(head -c $((at + 8)) "$out" | tail -c 4)
  at=$((at + 12 + length))
done
[ $at -eq "$size" ] && [ "$last" = "IEND" ] || fail "the PNG's chunks do not end in IEND at its end"
grep -aq "procsdf samples.$done_samples of $samples (interrupted)" "$out" ||
  fail "no 'procsdf samples' text chunk with $done_samples of $samples"
# A full decode where ImageMagick is installed (it checks every CRC and the image data).
if command -v identify >/dev/null; then
  dims=$(identify -format "%w %h" "$out" 2>&1) || fail "identify cannot read the PNG: $dims"
  [ "$dims" = "$width $height" ] || fail "identify reads '$dims'"
fi
echo "ok: interrupted after $done_samples of $samples samples, exit 130, ${width}x${height} PNG"
