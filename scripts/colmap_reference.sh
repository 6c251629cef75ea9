#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# COLMAP 3.8's reconstruction of a real image folder, as the independent
# reference the real-folder integration tests and the closing notes compare
# aat with (issue 13). COLMAP is a reference, not truth.
#
#   scripts/colmap_reference.sh IMAGES_DIR OUT_DIR [extra feature_extractor flags]
#
# Runs feature_extractor (one camera for the folder, COLMAP's default
# SIMPLE_RADIAL model started from EXIF), exhaustive_matcher, mapper and
# model_converter (TXT) with COLMAP's defaults, each under /usr/bin/time -v
# when present. Writes OUT_DIR/database.db, OUT_DIR/sparse/N,
# OUT_DIR/model_txt (the model with the most registered images),
# OUT_DIR/seconds.txt (wall seconds of each step and the total) and
# OUT_DIR/logs/. Skips everything when OUT_DIR/model_txt/images.txt exists.
# Environment: COLMAP (default: colmap), COLMAP_THREADS (default: all).
set -euo pipefail

[[ $# -ge 2 ]] || { echo "usage: $0 IMAGES_DIR OUT_DIR [feature_extractor flags]" >&2; exit 2; }
images=$1
out=$2
shift 2
colmap=${COLMAP:-colmap}
threads=${COLMAP_THREADS:--1}
command -v "$colmap" > /dev/null || { echo "colmap_reference.sh: $colmap not found" >&2; exit 1; }
[[ -d "$images" ]] || { echo "colmap_reference.sh: $images: no such folder" >&2; exit 1; }
if [[ -f "$out/model_txt/images.txt" ]]; then
  echo "colmap_reference.sh: $out/model_txt exists, nothing to do"
  exit 0
fi
rm -rf "$out"
mkdir -p "$out/logs" "$out/sparse"

timer=()
[[ -x /usr/bin/time ]] && timer=(/usr/bin/time -v)
total=0
: > "$out/seconds.txt"
step() {
  local name=$1
  shift
  local t0 t1
  t0=$(date +%s.%N)
  if ! "${timer[@]}" "$@" > "$out/logs/$name.log" 2>&1; then
    echo "colmap_reference.sh: $name failed, see $out/logs/$name.log" >&2
    exit 1
  fi
  t1=$(date +%s.%N)
  local s
  s=$(echo "$t1 - $t0" | bc)
  total=$(echo "$total + $s" | bc)
  echo "$name $s" >> "$out/seconds.txt"
}

step feature_extractor "$colmap" feature_extractor \
  --database_path "$out/database.db" --image_path "$images" \
  --ImageReader.single_camera 1 --SiftExtraction.use_gpu 0 \
  --SiftExtraction.num_threads "$threads" "$@"
step exhaustive_matcher "$colmap" exhaustive_matcher \
  --database_path "$out/database.db" --SiftMatching.use_gpu 0 \
  --SiftMatching.num_threads "$threads"
step mapper "$colmap" mapper \
  --database_path "$out/database.db" --image_path "$images" \
  --output_path "$out/sparse" --Mapper.num_threads "$threads"
best=
best_n=0
for model in "$out"/sparse/*/; do
  n=$("$colmap" model_analyzer --path "$model" 2>&1 | awk -F': ' '/Registered images/ { print $2 }')
  if [[ -n "$n" && "$n" -gt "$best_n" ]]; then best_n=$n; best=$model; fi
done
[[ -n "$best" ]] || { echo "colmap_reference.sh: the mapper made no model" >&2; exit 1; }
mkdir -p "$out/model_txt"
"$colmap" model_converter --input_path "$best" --output_path "$out/model_txt" \
  --output_type TXT > "$out/logs/model_converter.log" 2>&1
"$colmap" model_analyzer --path "$best" > "$out/logs/model_analyzer.log" 2>&1
echo "total $total" >> "$out/seconds.txt"
echo "colmap_reference.sh: $best_n images registered ($best), ${total} s; $out/model_txt"
