#!/usr/bin/env bash
# The engine loop's benchmark (bench/engine_loop_bench.cpp: 100 mannequinys, 1,036,600 vertices,
# one and two threads, LBS / sweep / sweep without its volume pass / mixed): medians of 7
# repetitions, every row's repetitions interleaved in random order so that a burst of load on a
# shared machine spreads over the rows; then, with valgrind, each mode's instructions a step on
# one thread (sweepskin-engine-loop under callgrind, 11 steps less 1, over 10), which do not move
# from run to run. Needs a build with SWEEPSKIN_BUILD_BENCH (SWEEPSKIN_BUILD_DIR, default build).
set -euo pipefail
cd "$(dirname "$0")/.."
build=${SWEEPSKIN_BUILD_DIR:-build}
"$build/bench/sweepskin_bench" --benchmark_filter="EngineLoop" \
  --benchmark_repetitions=7 --benchmark_enable_random_interleaving=true \
  --benchmark_report_aggregates_only=true --benchmark_format=json \
  2>/dev/null | node scripts/engine_loop_table.mjs
command -v valgrind >/dev/null || exit 0
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
steps() {  # mode frames [--no-volume] -> instructions inside Crowd::step
  valgrind --tool=callgrind --callgrind-out-file="$work/out" \
    "$build/samples/engine_loop/sweepskin-engine-loop" --threads 1 --mode "$1" --frames "$2" \
    "${@:3}" >/dev/null 2>&1
  callgrind_annotate --inclusive=yes --threshold=100 "$work/out" |
    awk '!found && /sweepskin::engine_loop::Crowd::step\(\)/ { gsub(",", "", $1); print $1 + 0; found = 1 }'
}
echo
echo "| instructions a step, one thread | LBS | sweep (× LBS) | sweep without volume (× LBS) | mixed (× LBS) |"
echo "|---|---|---|---|---|"
row="|"
lbs=0
for mode in "lbs" "sweep" "sweep --no-volume" "mixed"; do
  read -r -a args <<<"$mode"
  one=$(steps "${args[0]}" 1 "${args[@]:1}")
  eleven=$(steps "${args[0]}" 11 "${args[@]:1}")
  per=$(((eleven - one) / 10))
  [ "$lbs" = 0 ] && lbs=$per
  row+=" $(sed ':a;s/\B[0-9]\{3\}\>/,&/;ta' <<<"$per") ($(awk -v a="$per" -v b="$lbs" 'BEGIN { printf "%.3f", a / b }')) |"
done
echo "| 100 mannequinys $row"
