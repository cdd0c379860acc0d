#!/usr/bin/env bash
# The main job on the bundled character: installs what is missing, builds, bakes mannequiny into
# a .sweep asset (sweep limbs + displacement lattices, with its fit report), plays its "walk"
# clip with the sweep deformer and renders it headless (EGL; Mesa's llvmpipe where there is no
# GPU): one PNG per frame in out/walk/ and a labelled contact sheet out/walk.png.
set -euo pipefail
cd "$(dirname "$0")/.."

scripts/setup.sh
tool=build/tools/sweepskin/sweepskin
character=tests/data/mannequiny.glb
mkdir -p out
"$tool" bake "$character" -o out/mannequiny.sweep --report out/mannequiny.report.json
# The walk is a second long from 0.033 s: twelve frames across it.
"$tool" render out/mannequiny.sweep --mode sweep --clip walk --frames 0.0333:1.0:0.0833 \
  --size 240x360 -o out/walk --contact-sheet out/walk.png
echo "demo: baked out/mannequiny.sweep (report: out/mannequiny.report.json)"
echo "demo: rendered mannequiny's walk with the sweep deformer: frames in out/walk/, contact sheet out/walk.png"
