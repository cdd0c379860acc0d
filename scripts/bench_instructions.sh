#!/usr/bin/env bash
# Per-frame instruction counts of one character's frame under linear blend skinning and under the
# sweep, by part, from Valgrind's callgrind: unlike times on a shared machine they do not move
# from run to run, so they show what a change to the kernels costs or saves before a benchmark
# can. Each mode runs its one-character benchmark with 1 and with 11 repetitions (one frame
# each); the difference over 10 is one frame, without the set-up (loading, baking). Instructions
# are not time: the sweep's divides and square roots take longer per instruction than skinning's
# multiply-adds, so scripts/bench_table.sh stays the measure of speed. Needs a build and
# valgrind (apt-get install valgrind).
# Usage: scripts/bench_instructions.sh [Mannequiny|Synthetic]  (default Mannequiny; Synthetic is
# the benchmark's limb-only humanoid)
set -euo pipefail
cd "$(dirname "$0")/.."
command -v valgrind >/dev/null || {
  echo "bench_instructions.sh needs valgrind (apt-get install valgrind)." >&2
  exit 1
}
character=${1:-Mannequiny}
case "$character" in
  Mannequiny | Synthetic) ;;
  *)
    echo "bench_instructions.sh: unknown character '$character' (Mannequiny or Synthetic)." >&2
    exit 1
    ;;
esac
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

# Self instructions of the functions whose names match each part's pattern, one frame's worth.
parts=(
  "skinning|skin_blended|skin_rigid|skin_tail"
  "sweep kernel|blend_section"
  "seam bands|blend_seam"
  "section table|fill_table"
  "limb poses|pose_limb|plane_basis|delta_rotation|update_sweep|update_skin_matrices|table_limb"
  "volume pass|keep_volume|surface_positions|surface_motions|affine_volume|enclosed_volume|gain_for|interpolate_section"
)
count() {  # mode repetitions -> "total part1 part2 ..." instructions
  valgrind --tool=callgrind --callgrind-out-file="$work/$1.$2" build/bench/sweepskin_bench \
    --benchmark_filter="BM_${character}Crowd_$1/1\$" --benchmark_min_time=0.000001 \
    --benchmark_repetitions="$2" >/dev/null 2>&1
  # The frame: all that the crowd's per-frame task runs (inclusive), then each part's own.
  callgrind_annotate --inclusive=yes --threshold=100 "$work/$1.$2" |
    awk '/_Function_handler<void \(unsigned int\), \(anonymous namespace\)::crowd_frames/ {
           gsub(",", "", $1); if ($1 + 0 > frame) frame = $1 + 0 }
         END { printf "%d", frame }'
  callgrind_annotate --threshold=100 "$work/$1.$2" | awk -v parts="$(printf '%s\n' "${parts[@]}")" '
    BEGIN { n = split(parts, p, "\n"); for (i = 1; i <= n; i++) sub(/^[^|]*\|/, "", p[i]) }
    /^ *[0-9,]+ \(/ {
      c = $1; gsub(",", "", c)
      for (i = 1; i <= n; i++) if ($0 ~ p[i]) { sum[i] += c; break }
    }
    END { for (i = 1; i <= n; i++) printf " %d", sum[i]; print "" }'
}
echo "| per $character frame | LBS | sweep (× LBS) | sweep without volume (× LBS) |"
echo "|---|---|---|---|"
read -r -a lbs_1 <<<"$(count LinearBlend 1)"
read -r -a lbs_11 <<<"$(count LinearBlend 11)"
read -r -a sweep_1 <<<"$(count Sweep 1)"
read -r -a sweep_11 <<<"$(count Sweep 11)"
read -r -a plain_1 <<<"$(count SweepNoVolume 1)"
read -r -a plain_11 <<<"$(count SweepNoVolume 11)"
names=("the frame")
for part in "${parts[@]}"; do names+=("${part%%|*}"); done
ratio() { [ "$2" -gt 0 ] && awk -v a="$1" -v b="$2" 'BEGIN { printf " (%.3f)", a / b }' || true; }
for i in "${!names[@]}"; do
  lbs=$(((lbs_11[i] - lbs_1[i]) / 10))
  sweep=$(((sweep_11[i] - sweep_1[i]) / 10))
  plain=$(((plain_11[i] - plain_1[i]) / 10))
  printf '| %s | %d | %d%s | %d%s |\n' "${names[$i]}" "$lbs" "$sweep" "$(ratio "$sweep" "$lbs")" \
    "$plain" "$(ratio "$plain" "$lbs")"
done
