#!/usr/bin/env bash
# Reproduces the README's scan results: the detected joints against quaternius_men_casual's own
# skeleton (mesh and point clouds), bakes of scans never tuned on, the time of 10^5- and
# 10^6-point clouds, and the pictures in docs/images (scan_*.png): the built skeletons, and the
# scans in many poses, playing mannequiny's walk and run retargeted. Needs a build
# (scripts/setup.sh) and Node.
set -euo pipefail
cd "$(dirname "$0")/.."
tool=build/tools/sweepskin/sweepskin
render="node scripts/render_glb.mjs --z-up"
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
walk=tests/data/mannequiny.glb

echo "== detected joints against quaternius' skeleton"
build/tests/baker/baker_tests --gtest_filter='ScanRig.Quaternius*' | grep 'worst joint'

echo "== scans (skins ignored): quaternius, and characters the detection was not tuned on"
for f in quaternius_men_casual RobotExpressive mannequiny CesiumMan; do
  echo "-- $f.glb --scan"
  "$tool" bake --scan "tests/data/$f.glb" --clips-from "$walk" -o "$out/$f.sweep" 2>/dev/null
done

echo "== point clouds sampled from quaternius"
for n in 100000 1000000; do
  build/tests/sample_cloud tests/data/quaternius_men_casual.glb $n "$out/cloud$n.ply"
  start=$(date +%s.%N)
  "$tool" bake "$out/cloud$n.ply" --clips-from "$walk" -o "$out/cloud$n.sweep" 2>/dev/null
  end=$(date +%s.%N)
  awk -v s="$start" -v e="$end" 'BEGIN { printf "bake wall time %.2f s (read + rig + bake + write)\n", e - s }'
done

echo "== pictures"
pose() {  # ASSET NAME ARGS...: the sweep deformer's pose as a .glb
  local asset=$1 name=$2
  shift 2
  "$tool" pose "$out/$asset.sweep" --mode sweep "$@" -o "$out/$name.glb"
}
cat > "$out/pose.json" <<'JSON'
{"rotations": [
  {"joint": "shoulder_left", "axis": [0, 0, 1], "degrees": -60},
  {"joint": "elbow_left", "axis": [1, 0, 0], "degrees": 100},
  {"joint": "shoulder_right", "axis": [0, 0, 1], "degrees": 70},
  {"joint": "hip_left", "axis": [1, 0, 0], "degrees": -50},
  {"joint": "knee_left", "axis": [1, 0, 0], "degrees": 80},
  {"joint": "knee_right", "axis": [1, 0, 0], "degrees": 20}
]}
JSON
panels() {  # ASSET: bind, --rotate, pose file, walk at 0.1 and 0.6 s, run at 0.2 s
  local a=$1
  pose "$a" "$a-bind" --bind
  pose "$a" "$a-rotate" --rotate elbow_left=1,0,0,90 --rotate elbow_right=1,0,0,45 \
    --rotate knee_left=1,0,0,60 --rotate shoulder_right=0,0,1,40
  pose "$a" "$a-file" --pose-file "$out/pose.json"
  pose "$a" "$a-walk1" --clip walk --time 0.1
  pose "$a" "$a-walk2" --clip walk --time 0.6
  pose "$a" "$a-run" --clip run --time 0.2
  echo "$out/$a-bind.glb $out/$a-rotate.glb $out/$a-file.glb $out/$a-walk1.glb $out/$a-walk2.glb $out/$a-run.glb"
}
mkdir -p docs/images
# The built skeleton and the limbs' base surfaces (paper Fig. 2): quaternius' mesh and its cloud.
for a in quaternius_men_casual cloud100000; do
  for what in base skeleton; do
    "$tool" export "$out/$a.sweep" --what $what -o "$out/$a-$what.glb" >/dev/null
  done
done
$render docs/images/scan_rig.png 300 \
  "$out/quaternius_men_casual-base.glb=5b9bd5,$out/quaternius_men_casual-skeleton.glb=e0603a" \
  "$out/cloud100000-base.glb=5b9bd5,$out/cloud100000-skeleton.glb=e0603a"
$render docs/images/scan_quaternius.png 300 $(panels quaternius_men_casual)
$render docs/images/scan_robot.png 300 $(panels RobotExpressive)
$render docs/images/scan_cloud.png 300 $(panels cloud100000)
ls -l docs/images/scan_*.png
