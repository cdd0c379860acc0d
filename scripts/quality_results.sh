#!/usr/bin/env bash
# Reproduces the README's deformation tables (scripts/quality_table.mjs): the left elbow and knee
# of quaternius_men_casual and CesiumMan bent until 30-150 degrees lie between their bones
# (`--flex`: forward for the elbow, backward for the knee, about the axis across the limb whatever
# the rig's local axes; the bind poses bend them 8 and 25-29 degrees already); then the wrists
# twisted 90 and 180 degrees and the ankles 90, alone and with the elbow and knee bent 90 and
# 120, on those two and mannequiny; every mode with its defaults: the sweep (keeping volume),
# linear blend and dual quaternion skinning. Needs a build (scripts/setup.sh) and node.
set -euo pipefail
cd "$(dirname "$0")/.."
tool=build/tools/sweepskin/sweepskin
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
for f in quaternius_men_casual CesiumMan mannequiny; do
  "$tool" bake "tests/data/$f.glb" -o "$out/$f.sweep" >/dev/null 2>&1
done
report() {  # label kind file options...
  local label=$1 kind=$2 file=$3
  shift 3
  printf '%s\t%s\t%s\n' "$label" "$kind" "$("$tool" quality "$out/$file.sweep" --json "$@" | tr -d '\n')"
}
{
  for f in quaternius_men_casual CesiumMan; do
    name=${f%%_*}
    for degrees in 30 60 90 120 150; do
      report "$name $degrees°" bend "$f" --flex "arm_left=$degrees" --flex "leg_left=$degrees"
    done
  done
  for f in quaternius_men_casual CesiumMan mannequiny; do
    name=${f%%_*}
    report "$name wrist 90°, ankle 90°" twist "$f" --twist arm_left=90 --twist leg_left=90
    report "$name wrist 180°, ankle 90°" twist "$f" --twist arm_left=180 --twist leg_left=90
    for degrees in 90 120; do
      report "$name bent $degrees°, wrist 180°, ankle 90°" twist "$f" --flex "arm_left=$degrees" \
        --flex "leg_left=$degrees" --twist arm_left=180 --twist leg_left=90
    done
  done
} | node scripts/quality_table.mjs
