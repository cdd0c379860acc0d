#!/usr/bin/env bash
# Reproduces the README's scan results: the detected joints against the files' own skeletons
# (quaternius_men_casual's mesh and point clouds, as modelled and posed with its legs together;
# synthetic bodies), bakes of scans never tuned on and of quaternius with its legs together, the
# time of 10^5- and 10^6-point clouds, and the pictures in docs/images (scan_*.png): the built skeletons, and the
# scans in many poses, playing mannequiny's walk and run retargeted, drawn by `sweepskin render`.
# Needs a build (scripts/setup.sh) with an OpenGL 4.3 context (Mesa's llvmpipe will do).
set -euo pipefail
cd "$(dirname "$0")/.."
tool=build/tools/sweepskin/sweepskin
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
walk=tests/data/mannequiny.glb

echo "== detected joints against the files' own skeletons (quaternius as modelled and with its legs together), synthetic bodies"
build/tests/baker/baker_tests --gtest_filter='ScanRig.*:ScanFiles.Quaternius*:*UnseenScan.*' |
  grep 'worst joint'

echo "== scans (skins ignored): quaternius, and characters the detection was not tuned on"
for f in quaternius_men_casual RobotExpressive mannequiny CesiumMan; do
  echo "-- $f.glb --scan"
  "$tool" bake --scan "tests/data/$f.glb" --clips-from "$walk" -o "$out/$f.sweep" 2>/dev/null
done

echo "== quaternius with its legs together: hips turned 9 degrees inwards about the forward axis"
echo "   (the local axes below), knees back out by 18, as the scan tests pose it"
"$tool" pose tests/data/quaternius_men_casual.glb --bind \
  --rotate UpperLeg.L=0.9952,-0.0978,0,9 --rotate UpperLeg.R=0.9952,0.0978,0,9 \
  --rotate LowerLeg.L=0,0.0495,0.9988,-18 --rotate LowerLeg.R=0,0.0495,0.9988,18 \
  -o "$out/together.glb"
"$tool" rig "$out/together.glb" -o "$out/together.json" | grep -v '^joints by rule'
build/tests/sample_cloud "$out/together.glb" 1000000 "$out/together1000000.ply"
for f in together.glb together1000000.ply; do
  echo "-- $f"
  "$tool" bake --scan "$out/$f" -o "$out/together.sweep" 2>/dev/null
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
images=docs/images
mkdir -p "$images"
rm -f "$images"/scan_*.png  # pictures of earlier layouts go too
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
# A scan keeps its own coordinates, so the camera takes the up axis the rig detection found
# ("up": [0, 0, 1] in the rig file: up=z).
up_axis() {  # SCAN
  "$tool" rig "$1" -o "$out/up.json" >/dev/null
  tr -d ' \n' <"$out/up.json" | sed 's/.*"up":\[\([^]]*\)\].*/\1/' |
    awk -F, '{ for (i = 1; i <= 3; ++i)
                 if ($i * $i > 0.5) print ($i < 0 ? "-" : "") substr("xyz", i, 1) }'
}
# ASSET SCAN NAME: bind; --rotate elbows/knee/shoulder with --bend; the pose file (one picture
# each); mannequiny's walk and run retargeted (contact sheets); all with the sweep deformer.
panels() {
  local asset=$1 scan=$2 name=$3
  local args=("$asset" --mode sweep --camera "up=$(up_axis "$scan")")
  local still=("${args[@]}" --size 200x300) sheet=("${args[@]}" --size 160x240)
  "$tool" render "${still[@]}" --bind -o "$images/scan_${name}_bind.png" >/dev/null
  "$tool" render "${still[@]}" --rotate elbow_left=1,0,0,90 --rotate elbow_right=1,0,0,45 \
    --rotate knee_left=1,0,0,60 --rotate shoulder_right=0,0,1,40 --bend leg_right=40 \
    -o "$images/scan_${name}_rotate.png" >/dev/null
  "$tool" render "${still[@]}" --pose-file "$out/pose.json" -o "$images/scan_${name}_file.png" \
    >/dev/null
  "$tool" render "${sheet[@]}" --clip walk --frames 0.1:0.94:0.1667 \
    --contact-sheet "$images/scan_${name}_walk.png" >/dev/null
  "$tool" render "${sheet[@]}" --clip run --frames 0.0333:0.6:0.1 \
    --contact-sheet "$images/scan_${name}_run.png" >/dev/null
}
# The built skeleton over the limbs' base surfaces (paper Fig. 2) and the skin seen through:
# quaternius' mesh and its 10^5-point cloud.
for a in "quaternius_men_casual tests/data/quaternius_men_casual.glb quaternius" \
  "cloud100000 $out/cloud100000.ply cloud"; do
  read -r asset scan name <<<"$a"
  "$tool" render "$out/$asset.sweep" --bind --overlay skeleton,base --size 240x320 \
    --camera "up=$(up_axis "$scan")" -o "$images/scan_rig_$name.png" >/dev/null
done
panels "$out/quaternius_men_casual.sweep" tests/data/quaternius_men_casual.glb quaternius
panels "$out/RobotExpressive.sweep" tests/data/RobotExpressive.glb robot
panels "$out/cloud100000.sweep" "$out/cloud100000.ply" cloud
ls -l "$images"/scan_*.png
