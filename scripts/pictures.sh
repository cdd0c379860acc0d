#!/usr/bin/env bash
# Regenerates the README's pictures in docs/images/ with `sweepskin render` (needs a build,
# scripts/setup.sh): mannequiny's walk, the rest pose with its key ellipsoids, the base and the
# displaced surface, bent elbows and knees and twisted forearms under the sweep, linear blend
# and dual quaternion skinning (mannequiny and quaternius_men_casual), quaternius' elbow at 150
# degrees and bent 120 with the wrist twisted 180, the paper's scaling, a limb's lattice levels
# one by one, and the viewer (under xvfb-run). Every deformer with its defaults (the sweep keeps
# volume).
set -euo pipefail
cd "$(dirname "$0")/.."
tool=build/tools/sweepskin/sweepskin
images=docs/images
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
"$tool" bake tests/data/mannequiny.glb -o "$work/m.sweep" >/dev/null 2>&1
"$tool" bake tests/data/quaternius_men_casual.glb -o "$work/q.sweep" >/dev/null 2>&1
m=("$work/m.sweep" --bind)
# quaternius' bind pose lies on its back (its armature node stands it up); turn it upright.
q=("$work/q.sweep" --bind --rotate Root=1,0,0,-90)
render() { "$tool" render "$@" >/dev/null; }

render "$work/m.sweep" --mode sweep --clip walk --frames 0.0333:0.9:0.1667 --size 200x320 \
  --contact-sheet "$images/walk_sweep.png"
render "${m[@]}" --overlay ellipsoids,skeleton --size 360x480 -o "$images/rest_ellipsoids.png"
render "${m[@]}" --overlay base --size 360x480 -o "$images/base_surface.png"
render "${m[@]}" --mode sweep --overlay heat --size 360x480 -o "$images/displaced_heat.png"

# Bends and twists as scripts/quality_results.sh measures them: the left elbow (seen from
# above) and knee bent 120 degrees, the left forearm twisted 180 degrees at the wrist. The CPU
# backend, which has all three deformers.
for mode in sweep lbs dqs; do
  for character in mannequiny quaternius; do
    if [ "$character" = mannequiny ]; then
      base=("${m[@]}") elbow=lowerarm.l knee=calf.l wrist=hand.l
    else
      base=("${q[@]}") elbow=LowerArm.L knee=LowerLeg.L wrist=Hand.L
    fi
    render "${base[@]}" --backend cpu --mode "$mode" --bend arm_left=120 --size 240x240 \
      --camera yaw=20,pitch=55,zoom=3.5,joint=$elbow -o "$images/elbow_${character}_$mode.png"
    render "${base[@]}" --backend cpu --mode "$mode" --bend leg_left=120 --size 240x240 \
      --camera yaw=60,pitch=10,zoom=2.2,joint=$knee -o "$images/knee_${character}_$mode.png"
    render "${base[@]}" --backend cpu --mode "$mode" --twist arm_left=180 --size 240x240 \
      --camera yaw=0,pitch=15,zoom=3,joint=$wrist -o "$images/twist_${character}_$mode.png"
  done
done

# An acute elbow, 150 degrees between the bones, where the sweep keeps its volume without
# flattening it; and the elbow bent 120 degrees with the wrist twisted 180, where every ring of
# the forearm takes its share of the twist.
for mode in sweep lbs dqs; do
  render "${q[@]}" --backend cpu --mode "$mode" --flex arm_left=150 --size 240x240 \
    --camera yaw=20,pitch=55,zoom=3.5,joint=LowerArm.L -o "$images/elbow150_quaternius_$mode.png"
  render "${q[@]}" --backend cpu --mode "$mode" --flex arm_left=120 --twist arm_left=180 \
    --size 240x240 --camera yaw=20,pitch=55,zoom=3.5,joint=LowerArm.L \
    -o "$images/bend_twist_quaternius_$mode.png"
done

# The paper's scaling figure: every limb's moving ellipse as baked, 120 %, 80 % and muscular.
limbs=(arm_left arm_right leg_left leg_right)
for variant in "original 1" "fat 1.2" "thin 0.8" "muscular 1,muscle=0.5"; do
  read -r name factor <<<"$variant"
  scales=()
  for limb in "${limbs[@]}"; do scales+=(--scale "$limb=$factor"); done
  render "${m[@]}" --mode sweep "${scales[@]}" --size 200x300 -o "$images/scale_$name.png"
done
# Multi-resolution editing (the paper's lattice hierarchy): quaternius' left arm drawn with its
# lattice levels 0..k (residuals off), from the base sweep (no detail) to the exact surface.
for k in base 0 1 2 3 exact; do
  case $k in
    base) detail="all=0,residual=0" ;;
    exact) detail="all=1,residual=1" ;;
    *)
      weights=""
      for level in 0 1 2 3 4 5; do weights+=",$([ "$level" -le "$k" ] && echo 1 || echo 0)"; done
      detail="all=${weights#,},residual=0"
      ;;
  esac
  render "${q[@]}" --mode sweep --detail "$detail" --size 200x200 \
    --camera yaw=0,pitch=10,zoom=3,joint=LowerArm.L -o "$images/levels_$k.png"
done
# The viewer, where an X server can be started.
if command -v xvfb-run >/dev/null; then
  xvfb-run -a -s "-screen 0 1024x768x24" build/samples/viewer/sweepskin-viewer "$work/m.sweep" \
    --clip walk --keys HF --size 720x420 --frames 12 --screenshot "$images/viewer.png" >/dev/null
fi
ls -l "$images"
