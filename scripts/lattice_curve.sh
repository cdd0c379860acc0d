#!/usr/bin/env bash
# The lattice trial (README "Lattices sized to the data"): for every fixture that bakes, the
# lattice-only rest-pose error against the bytes the lattice levels take per limb vertex, for MBA
# and the least-squares fit at 1..6 levels and adaptive (the default). Builds the trial program in
# the build folder (SWEEPSKIN_BUILD_DIR, default build) and writes the table to stdout and to
# out/lattice_curve.md. Files given as arguments (a point cloud, say) get their rows after the fixtures.
set -euo pipefail
cd "$(dirname "$0")/.."
build=${SWEEPSKIN_BUILD_DIR:-build}
cmake --build "$build" --target lattice_curve >/dev/null
mkdir -p out
fixtures=()
for f in mannequiny quaternius_men_casual CesiumMan RobotExpressive RiggedFigure; do
  fixtures+=("tests/data/$f.glb")
done
"$build/tests/baker/lattice_curve" "${fixtures[@]}" "$@" | tee out/lattice_curve.md
