#!/usr/bin/env bash
# Reproduces the README's results: bakes each fixture twice (the bytes must match), prints the
# per-limb report table and the wall time of each bake. Needs a build (scripts/setup.sh).
set -euo pipefail
cd "$(dirname "$0")/.."
tool=build/tools/sweepskin/sweepskin
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
for f in mannequiny quaternius_men_casual CesiumMan RobotExpressive RiggedFigure; do
  echo "== $f.glb"
  start=$(date +%s.%N)
  "$tool" bake "tests/data/$f.glb" -o "$out/$f.sweep" --report "$out/$f.json" 2>/dev/null
  end=$(date +%s.%N)
  "$tool" bake "tests/data/$f.glb" -o "$out/$f.again.sweep" >/dev/null 2>&1
  if cmp -s "$out/$f.sweep" "$out/$f.again.sweep"; then same=identical; else same=DIFFERENT; fi
  awk -v s="$start" -v e="$end" -v same="$same" 'BEGIN { printf "bake wall time %.3f s (load + bake + write); second bake: %s bytes\n", e - s, same }'
done
