#!/usr/bin/env bash
# Reproduces the README's deformation table: the left elbow and knee of quaternius_men_casual and
# CesiumMan bent until 30-150 degrees lie between their bones (`--flex`: forward for the elbow,
# backward for the knee, about the axis across the limb whatever the rig's local axes; the bind
# poses bend them 8 and 25-29 degrees already), and the forearms of quaternius and
# mannequiny twisted 180 degrees at the wrist, in every mode: sweep (with its volume option),
# linear blend and dual quaternion skinning. Needs a build (scripts/setup.sh).
set -euo pipefail
cd "$(dirname "$0")/.."
tool=build/tools/sweepskin/sweepskin
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
for f in quaternius_men_casual CesiumMan mannequiny; do
  "$tool" bake "tests/data/$f.glb" -o "$out/$f.sweep" >/dev/null 2>&1
done
for f in quaternius_men_casual CesiumMan; do
  for degrees in 30 60 90 120 150; do
    echo "== $f, left elbow and knee bent to $degrees degrees between the bones"
    "$tool" quality "$out/$f.sweep" --volume --flex "arm_left=$degrees" --flex "leg_left=$degrees" |
      grep -E '^limb|^(arm|leg)_left'
  done
done
for f in quaternius_men_casual mannequiny; do
  echo "== $f, left forearm twisted 180 degrees at the wrist"
  "$tool" quality "$out/$f.sweep" --twist arm_left=180 | grep -E '^limb|^arm_left'
done
