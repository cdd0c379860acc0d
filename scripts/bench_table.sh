#!/usr/bin/env bash
# Per-frame cost of the sweep against linear blend and dual quaternion skinning: one baked
# mannequiny and crowds of 10 and 100 sharing its asset, one thread and all threads. Prints the
# medians of 5 repetitions as a table (ratios to LBS from the same run). Needs a build.
set -euo pipefail
cd "$(dirname "$0")/.."
build/bench/sweepskin_bench --benchmark_filter=MannequinyCrowd --benchmark_repetitions=5 \
  --benchmark_report_aggregates_only=true --benchmark_format=json 2>/dev/null |
  node scripts/bench_table.mjs
