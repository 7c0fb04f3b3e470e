#!/usr/bin/env bash
# Signals during `procsdf render` (docs/ROBUSTNESS.md, "Interrupting and long renders"):
# 1. SIGINT twice in quick succession, as `timeout -s INT` delivers it (the child, then its
#    group), in 20 runs: every run exits 130 having written a whole PNG.
# 2. Ctrl-C during a long pipeline compile (a union of 3,000 spheres, no caches): the command ends
#    within a few seconds, killed by the signal, having written nothing.
# usage: signal_test.sh PROCSDF SCENE WORKDIR
set -u
procsdf=$(realpath "$1") scene=$(realpath "$2") work=$3
source "$(dirname "${BASH_SOURCE[0]}")/cli_test_lib.sh"
cli_test_begin "$work"

# A PNG whose last chunk is IEND at the file's end: the write was not cut short.
whole_png() {
  [ "$(head -c 8 "$1" | od -An -tx1 | tr -d ' \n')" = "89504e470d0a1a0a" ] &&
    [ "$(tail -c 12 "$1" | od -An -tx1 | tr -d ' \n')" = "0000000049454e44ae426082" ]
}

# Waits up to $2 tenths of a second for process $1 to end; 0 when it did.
wait_gone() {
  for _ in $(seq "$2"); do kill -0 "$1" 2>/dev/null || return 0; sleep 0.1; done
  return 1
}

runs=20
for run in $(seq $runs); do
  out="run$run.png" log="run$run.txt"
  # Its own process group, as a job under `timeout` has: the second signal goes to the group.
  setsid "$procsdf" render "$scene" -o "$out" --width 48 --height 32 --samples 1000000 --progress 2>"$log" &
  pid=$!
  for _ in $(seq 1200); do
    grep -q "/1000000 samples" "$log" 2>/dev/null && break
    kill -0 $pid 2>/dev/null || break
    sleep 0.05
  done
  grep -q "/1000000 samples" "$log" || { kill -9 $pid 2>/dev/null; fail "run $run: no progress line"; continue; }
  kill -INT $pid
  kill -INT -- -$pid
  wait_gone $pid 600 || { kill -9 $pid; fail "run $run: still running 60 s after SIGINT"; }
  wait $pid
  rc=$?
  [ $rc -eq 130 ] || fail "run $run: exit status $rc, expected 130 ($(tail -1 "$log"))"
  grep -q "^interrupted after [0-9]* of 1000000 samples, wrote $out" "$log" || fail "run $run: no 'interrupted after' line"
  whole_png "$out" || fail "run $run: $out is missing or cut short"
done
echo "double SIGINT: $runs runs done"

# A compile that takes far longer than the test waits.
{
  printf '{"procsdf": 1, "camera": {"position": [0, 0, 60], "target": [0, 0, 0], "fov_y": 40},\n'
  printf ' "render": {"width": 16, "height": 16, "samples": 1},\n'
  printf ' "materials": {"m": {"type": "diffuse"}},\n "nodes": {\n'
  names=""
  for i in $(seq 0 2999); do
    printf '  "s%d": {"type": "sphere", "radius": 0.4},\n' $i
    printf '  "t%d": {"type": "translate", "input": "s%d", "offset": [%d, %d, %d]},\n' $i $i $((i % 15 - 7)) $((i / 15 % 15 - 7)) $((i / 225 - 7))
    names="$names${names:+, }\"t$i\""
  done
  printf '  "all": {"type": "union", "inputs": [%s]},\n' "$names"
  printf '  "obj": {"type": "object", "input": "all", "material": "m"}},\n "objects": ["obj"]}\n'
} >big.json
setsid "$procsdf" render big.json -o big.png --no-cache 2>big.txt &
pid=$!
sleep 3
if ! kill -0 $pid 2>/dev/null; then
  echo "the 3,000-sphere union compiled in under 3 s here ($(cat big.txt)); nothing to interrupt"
else
  kill -INT $pid
  sent=$(date +%s%N)
  wait_gone $pid 50 || { kill -9 $pid; fail "Ctrl-C during the compile: still running 5 s later"; }
  wait $pid
  rc=$?
  took=$((($(date +%s%N) - sent) / 1000000))
  [ $rc -eq 130 ] || fail "Ctrl-C during the compile: exit status $rc, expected 130 (killed by SIGINT)"
  grep -q "interrupted before the first sample; nothing written" big.txt || fail "Ctrl-C during the compile: $(cat big.txt)"
  [ -e big.png ] && fail "Ctrl-C during the compile wrote big.png"
  echo "Ctrl-C during the compile: ended ${took} ms after the signal"
fi

cli_test_end "all signal checks passed"
