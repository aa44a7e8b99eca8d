#!/usr/bin/env bash
# Instructions for one frame of `fixshade bench`, counted by callgrind as (frames 3 - frames 1) / 2,
# which repeats exactly from run to run. Usage: scripts/instructions-per-frame.sh SCENE [bench args]
# Builds the `perf` profile (release without overflow checks, whose ranges the tests prove).
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --profile perf -p fixshade -q
bin=target/perf/fixshade
count() {
  local out; out=$(mktemp)
  valgrind --tool=callgrind --callgrind-out-file="$out" "$bin" bench "$@" >/dev/null 2>"$out.log"
  grep -o 'Collected : [0-9]*' "$out.log" | awk '{print $3}'
  rm -f "$out" "$out.log"
}
one=$(count "$@" --frames 1)
three=$(count "$@" --frames 3)
echo "$(( (three - one) / 2 )) instructions per frame: fixshade bench $* (callgrind, (3 frames - 1 frame) / 2)"
