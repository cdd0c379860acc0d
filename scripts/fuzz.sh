#!/usr/bin/env bash
# Builds the libFuzzer targets (tests/fuzz) with clang into build-fuzz and runs each for SECONDS
# (default 60) from its corpus, its regression inputs and its seed fixtures, each input bounded in
# memory and time. Exits non-zero on any finding: the input that found it is in
# build-fuzz/findings/<target>/, to be fixed and then added to tests/fuzz/regressions/<target>/,
# which the normal suite replays. New inputs the fuzzer finds stay in build-fuzz (its corpus is
# copied there), so the checked-in corpus changes only by hand.
# SWEEPSKIN_FUZZ_SEED fixes libFuzzer's seed (0, the default: a new one each run) and
# SWEEPSKIN_FUZZ_RUNS the number of inputs (within SECONDS), so that a run can be repeated
# exactly on any machine: scripts/test.sh fixes both.
# Usage: scripts/fuzz.sh [SECONDS]
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-60}
case "$seconds" in '' | *[!0-9]*) echo "fuzz.sh: SECONDS must be a whole number, not '$seconds'." >&2; exit 2 ;; esac

# clang and its runtimes (libFuzzer, the sanitizers) from Debian, where missing.
missing=()
for p in clang libclang-rt-14-dev; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  sudo=""
  [ "$(id -u)" -ne 0 ] && sudo="sudo"
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi
build=build-fuzz
if [ ! -f "$build/build.ninja" ]; then
  CC=clang CXX=clang++ cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DSWEEPSKIN_FUZZ=ON -DSWEEPSKIN_BUILD_GPU=OFF -DSWEEPSKIN_BUILD_BENCH=OFF >/dev/null
fi
cmake --build "$build" -j"$(nproc)"

status=0
for program in "$build"/tests/fuzz/fuzz_*; do
  [ -x "$program" ] && [ -f "$program.seeds" ] || continue
  target=$(basename "$program")
  what=${target#fuzz_}
  work="$build/corpus/$what" findings="$build/findings/$what"
  mkdir -p "$work" "$findings"
  cp -n tests/fuzz/corpus/"$what"/* "$work"/ 2>/dev/null || true
  [ -d tests/fuzz/regressions/"$what" ] && cp -n tests/fuzz/regressions/"$what"/* "$work"/ 2>/dev/null || true
  while read -r seed; do [ -n "$seed" ] && cp -n "$seed" "$work"/; done <"$program.seeds"
  log="$build/$target.log"
  start=$(date +%s%N)
  if ASAN_OPTIONS=detect_leaks=1:allocator_may_return_null=1 UBSAN_OPTIONS=print_stacktrace=1 \
    TMPDIR="$build" "$program" -max_total_time="$seconds" -rss_limit_mb=2048 -timeout=25 \
    -seed="${SWEEPSKIN_FUZZ_SEED:-0}" -runs="${SWEEPSKIN_FUZZ_RUNS:--1}" \
    -max_len=1048576 -artifact_prefix="$findings/" -print_final_stats=1 "$work" >"$log" 2>&1; then
    runs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' || echo 0)
    ms=$(( ($(date +%s%N) - start) / 1000000 + 1 ))
    echo "$target: clean, $runs inputs in $((ms / 1000)).$((ms % 1000 / 100)) s ($((runs * 1000 / ms)) per second)"
  else
    echo "$target: FINDING (see $log and $findings)"
    grep -m3 -E 'ERROR|invariant|runtime error|Assertion' "$log" || true
    status=1
  fi
done
exit $status
