# Sourced by the command-line test scripts (file_safety_test.sh, signal_test.sh): a fresh work
# folder to run in, and a count of failures that the last call turns into the exit status.

# cli_test_begin WORKDIR: empties WORKDIR and moves into it.
cli_test_begin() {
  rm -rf "$1"
  mkdir -p "$1"
  cd "$1" || exit 1
  failures=0
}

# fail MESSAGE: one failure; the script goes on, so one run reports them all.
fail() {
  echo "FAIL: $*"
  failures=$((failures + 1))
}

# cli_test_end MESSAGE: exit 1 with the count if anything failed, else print MESSAGE.
cli_test_end() {
  if [ "$failures" -ne 0 ]; then
    echo "$failures failures"
    exit 1
  fi
  echo "$1"
}
