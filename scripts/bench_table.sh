#!/usr/bin/env bash
# Per-frame cost of the sweep against linear blend and dual quaternion skinning: one baked
# character and crowds sharing its asset (about 100k and 1M vertices; mannequiny and the tests'
# synthetic humanoid), one thread and all threads, then mannequiny's on the GPU backend (GPU time
# from timer queries, and the CPU's time in the uploads) when an OpenGL 4.3 context can be made.
# Prints the medians of 7 repetitions as tables (ratios to LBS from the same run); the
# repetitions of all rows run in random order, so that a burst of load on a shared machine
# spreads over the rows instead of skewing one; last, what one edit of a limb's detail costs
# (set_detail: its lattices re-evaluated, its vertices redrawn). Needs a build.
set -euo pipefail
cd "$(dirname "$0")/.."
build/bench/sweepskin_bench --benchmark_filter="Crowd|DetailEdit" \
  --benchmark_repetitions=7 --benchmark_enable_random_interleaving=true \
  --benchmark_report_aggregates_only=true --benchmark_format=json \
  2>/dev/null | node scripts/bench_table.mjs
