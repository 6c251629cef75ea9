#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# aat against Debian's COLMAP 3.8 (CPU) on a rendered simulation preset, in
# one run (issues 6 and 7):
#   1. aat simulate --preset P (skipped when DIR/sim already holds it);
#   2. aat run (extract, pairs, match, tracks, orientation, adjust, evaluate,
#      export; stage times from its log);
#   3. COLMAP: feature_extractor (OPENCV camera started at the project's
#      certificate, one camera), the GNSS priors written to its database
#      (bench/colmap_priors.cc), spatial_matcher with those priors (radius:
#      the largest centre distance of a pair aat selects), mapper,
#      model_aligner to the prior projection centres, model_converter to text;
#   4. the verified matches of both databases against the simulator's truth
#      (bench/match_accuracy.cc) and both models at the ICPs against the true
#      ICP coordinates (bench/model_accuracy.cc).
# Every process runs under /usr/bin/time -v (DIR/time/*.txt). The tables go
# to stdout and DIR/comparison.md.
#
#   bench/vs_colmap.sh [--preset rendered|rendered-small] [--out DIR]
#                      [--threads N] [--aat-flags "..."] [--colmap-flags "..."]
#                      [--report-only]
#
# --report-only evaluates and tabulates the results already in DIR.
# --aat-flags are added to `aat run` (default: --boresight-sigma 0.15, the
# matching prior's allowance for the uncalibrated boresight); --colmap-flags to feature_extractor
# (e.g. "--SiftExtraction.max_image_size 4000" for full resolution; COLMAP's
# default is 3200 px). Environment: AAT_BUILD_DIR (default: build/ beside
# this folder), COLMAP (default: colmap).
set -euo pipefail

preset=rendered-small
out=
threads=0
# The uncertainty of the uncalibrated boresight (the project has no
# calibration file) for the matching prior, as rendered_small_test uses.
aat_flags="--boresight-sigma 0.15"
colmap_flags=
report_only=0
while [[ $# -gt 0 ]]; do
  case "$1" in
    --preset) preset=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    --threads) threads=$2; shift 2 ;;
    --aat-flags) aat_flags=$2; shift 2 ;;
    --colmap-flags) colmap_flags=$2; shift 2 ;;
    --report-only) report_only=1; shift ;;
    -h|--help) sed -n '2,30p' "$0"; exit 0 ;;
    *) echo "vs_colmap.sh: unknown argument $1" >&2; exit 2 ;;
  esac
done
case "$preset" in
  rendered|rendered-small) ;;
  *) echo "vs_colmap.sh: --preset rendered or rendered-small" >&2; exit 2 ;;
esac
[[ -n "$out" ]] || out=/tmp/aat_vs_colmap_$preset
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
build=${AAT_BUILD_DIR:-$here/../build}
aat=$build/pipeline/aat
match_accuracy=$build/bench/aat_match_accuracy
model_accuracy=$build/bench/aat_model_accuracy
colmap_priors=$build/bench/aat_colmap_priors
colmap=${COLMAP:-colmap}
for exe in "$aat" "$match_accuracy" "$model_accuracy" "$colmap_priors"; do
  [[ -x "$exe" ]] || { echo "vs_colmap.sh: $exe missing (build it)" >&2; exit 1; }
done
command -v "$colmap" > /dev/null || { echo "vs_colmap.sh: colmap not found" >&2; exit 1; }
command -v sqlite3 > /dev/null || { echo "vs_colmap.sh: sqlite3 not found" >&2; exit 1; }
export QT_QPA_PLATFORM=offscreen
cores=$(nproc)
colmap_threads=$threads
[[ "$threads" -gt 0 ]] || colmap_threads=-1

mkdir -p "$out/time" "$out/logs"
out=$(cd "$out" && pwd)

# timed NAME CMD...: runs CMD under /usr/bin/time -v, output in logs/NAME.log.
timed() {
  local name=$1; shift
  local before after
  before=$(cut -d' ' -f1-3 /proc/loadavg)
  echo "$*" >> "$out/commands.txt"
  echo "[$(date +%T)] $name: $*" >&2
  if ! /usr/bin/time -v -o "$out/time/$name.txt" "$@" > "$out/logs/$name.log" 2>&1; then
    echo "vs_colmap.sh: $name failed, see $out/logs/$name.log" >&2
    tail -20 "$out/logs/$name.log" >&2
    exit 1
  fi
  after=$(cut -d' ' -f1-3 /proc/loadavg)
  echo "$name: before $before, after $after" >> "$out/loads.txt"
  echo "[$(date +%T)] $name: $(wall "$name") s" >&2
}
# Wall time in s of a timed step.
wall() {
  awk -F': ' '/Elapsed \(wall clock\)/ {
      n = split($2, a, ":"); s = 0; for (i = 1; i <= n; ++i) s = 60 * s + a[i];
      printf "%.1f", s }' "$out/time/$1.txt"
}
max_rss_mb() {
  awk -F': ' '/Maximum resident set size/ { printf "%.0f", $2 / 1024 }' "$out/time/$1.txt"
}
cpu_percent() {
  awk -F': ' '/Percent of CPU/ { print $2 }' "$out/time/$1.txt"
}
# value FILE KEY: the "KEY value" line of a bench program's output.
value() { awk -v k="$2" '$1 == k { print $2; exit }' "$1"; }
# Arithmetic with awk: calc "expr".
calc() { awk "BEGIN { printf \"%.${2:-2}f\", $1 }"; }

sim=$out/sim
project=$sim/$preset/project.yaml
cdir=$out/colmap
images=$sim/$preset/images
stage() {
  awk -v s="$1" '$1 == "stage" && $2 == s ":" { printf "%.1f", $3; exit }' "$out/logs/aat_run.log"
}
# Robust alignment: inliers within 20 times the GNSS sigma of the project.
gnss_sigma=$(awk '/gnss_sigma_m/ { gsub(/[^0-9.,]/, "", $2); split($2, a, ","); print a[1]; exit }' "$project" 2> /dev/null || true)
[[ -n "$gnss_sigma" ]] || gnss_sigma=0.1
align_error=$(calc "20 * $gnss_sigma" 3)
if [[ $report_only -eq 0 ]]; then
  # 1. Simulation.
  rm -f "$out/commands.txt" "$out/loads.txt"
  if [[ ! -f "$project" ]]; then
    timed simulate nice "$aat" simulate --preset "$preset" --out "$sim"
  fi

  # 2. aat run.
  rm -rf "$out/aat"
  # shellcheck disable=SC2086
  timed aat_run "$aat" run "$project" --out "$out/aat" --no-html --threads "$threads" $aat_flags

  # 3. COLMAP.
  rm -rf "$cdir"
  mkdir -p "$cdir/sparse" "$cdir/aligned" "$cdir/aligned_txt"
  "$colmap_priors" "$project" > "$cdir/camera.txt"
  camera_model=$(value "$cdir/camera.txt" camera_model)
  camera_params=$(value "$cdir/camera.txt" camera_params)
  # shellcheck disable=SC2086
  timed colmap_feature_extractor "$colmap" feature_extractor \
    --database_path "$cdir/database.db" --image_path "$images" \
    --ImageReader.camera_model "$camera_model" --ImageReader.single_camera 1 \
    --ImageReader.camera_params "$camera_params" \
    --SiftExtraction.use_gpu 0 --SiftExtraction.num_threads "$colmap_threads" $colmap_flags
  "$colmap_priors" "$project" --database "$cdir/database.db" --ref-images "$cdir/ref_images.txt" \
    > "$cdir/priors.txt"
  max_distance=$(calc "$(value "$cdir/priors.txt" max_pair_distance_m) * 1.01" 1)
  timed colmap_spatial_matcher "$colmap" spatial_matcher \
    --database_path "$cdir/database.db" --SiftMatching.use_gpu 0 \
    --SiftMatching.num_threads "$colmap_threads" \
    --SpatialMatching.is_gps 0 --SpatialMatching.ignore_z 1 \
    --SpatialMatching.max_distance "$max_distance"
  timed colmap_mapper "$colmap" mapper \
    --database_path "$cdir/database.db" --image_path "$images" \
    --output_path "$cdir/sparse" --Mapper.num_threads "$colmap_threads"
  # The largest model (COLMAP numbers them 0, 1, ... in the order found).
  best_model=
  best_images=-1
  for model in "$cdir"/sparse/*/; do
    n=$("$colmap" model_analyzer --path "$model" 2>&1 | awk -F': ' '/Registered images/ { print $2 }')
    if [[ -n "$n" && "$n" -gt "$best_images" ]]; then best_images=$n; best_model=$model; fi
  done
  [[ -n "$best_model" ]] || { echo "vs_colmap.sh: COLMAP's mapper made no model" >&2; exit 1; }
  timed colmap_model_aligner "$colmap" model_aligner \
    --input_path "$best_model" --output_path "$cdir/aligned" \
    --ref_images_path "$cdir/ref_images.txt" --ref_is_gps 0 \
    --alignment_type custom --robust_alignment 1 \
    --robust_alignment_max_error "$align_error"
  "$colmap" model_converter --input_path "$cdir/aligned" \
    --output_path "$cdir/aligned_txt" --output_type TXT > "$out/logs/colmap_model_converter.log" 2>&1
fi
num_images=$(ls "$images" | wc -l)
num_colmap_models=$(ls -d "$cdir"/sparse/*/ | wc -l)

# 4. Evaluation against the truth.
"$match_accuracy" "$project" "$out/aat/workspace/database.db" > "$out/match_accuracy_aat.txt"
"$match_accuracy" "$project" "$cdir/database.db" > "$out/match_accuracy_colmap.txt"
"$model_accuracy" "$project" "$out/aat/colmap" > "$out/model_accuracy_aat.txt"
"$model_accuracy" "$project" "$cdir/aligned_txt" > "$out/model_accuracy_colmap.txt"

# Tables.
ma=$out/match_accuracy_aat.txt; mc=$out/match_accuracy_colmap.txt
oa=$out/model_accuracy_aat.txt; oc=$out/model_accuracy_colmap.txt
aat_pairs=$(grep -vc '^#' "$out/aat/workspace/pairs.txt" || true)
colmap_pairs=$(sqlite3 "$cdir/database.db" "SELECT COUNT(*) FROM matches;")
t_extract=$(stage extract); t_pairs=$(stage pairs); t_match=$(stage match)
t_tracks=$(stage tracks); t_orientation=$(stage orientation); t_adjust=$(stage adjust)
t_evaluate=$(stage evaluate); t_export=$(stage export)
t_aat=$(wall aat_run)
c_extract=$(wall colmap_feature_extractor); c_match=$(wall colmap_spatial_matcher)
c_mapper=$(wall colmap_mapper); c_align=$(wall colmap_model_aligner)
c_total=$(calc "$c_extract + $c_match + $c_mapper + $c_align" 1)
a_em=$(calc "$t_extract + $t_pairs + $t_match" 1)
c_em=$(calc "$c_extract + $c_match" 1)
icp() {  # icp FILE: "x / y / z (n)"
  printf "%s / %s / %s (%s ICPs, %s failed)" \
    "$(calc "$(value "$1" icp_rms_x_m)" 3)" "$(calc "$(value "$1" icp_rms_y_m)" 3)" \
    "$(calc "$(value "$1" icp_rms_z_m)" 3)" "$(value "$1" icp_points)" "$(value "$1" icp_failed)"
}
{
  echo "# aat vs COLMAP 3.8 (CPU) on \`$preset\`"
  echo
  echo "$num_images images of $(awk '/image_size_px/ { s = $0; gsub(/[^0-9,]/, "", s); sub(",", " x ", s); print s " px"; exit }' "$project"), $cores cores, $(date -u '+%Y-%m-%d %H:%M UTC'). Times are wall-clock seconds."
  echo
  echo "## Tie points (issue 6)"
  echo
  echo "| | aat | COLMAP |"
  echo "|---|---|---|"
  echo "| extraction, s (per image) | $t_extract ($(calc "$t_extract / $num_images" 2)) | $c_extract ($(calc "$c_extract / $num_images" 2)) |"
  echo "| pairs + matching + verification, s (pairs; per pair) | $(calc "$t_pairs + $t_match" 1) ($aat_pairs; $(calc "($t_pairs + $t_match) / $aat_pairs" 3)) | $c_match ($colmap_pairs; $(calc "$c_match / $colmap_pairs" 3)) |"
  echo "| extraction + matching, s | $a_em | $c_em |"
  echo "| throughput, aat / COLMAP | $(calc "$c_em / $a_em" 2) x | 1 |"
  echo "| keypoints per image | $(calc "$(value "$ma" keypoints_per_image)" 0) | $(calc "$(value "$mc" keypoints_per_image)" 0) |"
  echo "| tie points per image (keypoints with a verified match) | $(calc "$(value "$ma" matched_keypoints_per_image)" 0) | $(calc "$(value "$mc" matched_keypoints_per_image)" 0) |"
  echo "| verified pairs | $(value "$ma" verified_pairs) | $(value "$mc" verified_pairs) |"
  echo "| verified matches | $(value "$ma" matches) | $(value "$mc" matches) |"
  echo "| RMS vs truth (matches within 2 px), px | $(calc "$(value "$ma" rms_px)" 3) | $(calc "$(value "$mc" rms_px)" 3) |"
  echo "| median error vs truth, px | $(calc "$(value "$ma" median_px)" 3) | $(calc "$(value "$mc" median_px)" 3) |"
  echo "| outliers (> 2 px or outside), % | $(calc "100 * $(value "$ma" outlier_share)" 3) | $(calc "100 * $(value "$mc" outlier_share)" 3) |"
  echo
  echo "## Whole job (issue 7)"
  echo
  echo "| stage | aat, s | COLMAP, s |"
  echo "|---|---|---|"
  echo "| features | extract $t_extract | feature_extractor $c_extract |"
  echo "| pairs, matching, verification | pairs $t_pairs + match $t_match | spatial_matcher $c_match |"
  echo "| tracks / orientation | tracks $t_tracks + orientation $t_orientation + adjust $t_adjust | mapper $c_mapper |"
  echo "| georeferencing, reports | evaluate $t_evaluate + export $t_export | model_aligner $c_align |"
  echo "| total (process wall time) | $t_aat | $c_total |"
  echo "| total, aat / COLMAP | $(calc "$t_aat / $c_total" 3) | 1 |"
  echo "| peak memory (max RSS), MB | $(max_rss_mb aat_run) | extract $(max_rss_mb colmap_feature_extractor), match $(max_rss_mb colmap_spatial_matcher), mapper $(max_rss_mb colmap_mapper) |"
  echo "| CPU use | $(cpu_percent aat_run) | extract $(cpu_percent colmap_feature_extractor), match $(cpu_percent colmap_spatial_matcher), mapper $(cpu_percent colmap_mapper) |"
  echo "| registered images | $(value "$oa" registered_images) of $num_images | $(value "$oc" registered_images) of $num_images (largest of $num_colmap_models models) |"
  echo "| tie points (3D points) | $(value "$oa" points) | $(value "$oc" points) |"
  echo "| mean track length | $(calc "$(value "$oa" mean_track_length)" 2) | $(calc "$(value "$oc" mean_track_length)" 2) |"
  echo "| reprojection RMS (x, y pooled), px | $(calc "$(value "$oa" reprojection_rms_px)" 3) | $(calc "$(value "$oc" reprojection_rms_px)" 3) |"
  echo "| RMS at ICPs X / Y / Z, m | $(icp "$oa") | $(icp "$oc") |"
  echo
  echo "aat georeferences by its integrated adjustment (GNSS/IMU and the project's control points); COLMAP by model_aligner to the prior projection centres (robust, inliers within $align_error m). ICPs are intersected with each tool's poses and cameras held fixed and compared with their true coordinates."
  echo
  echo "Load average (1, 5, 15 min) before and after each step:"
  echo
  sed 's/^/- /' "$out/loads.txt" 2> /dev/null || true
  echo
  echo "Commands:"
  echo
  echo '```'
  cat "$out/commands.txt" 2> /dev/null || true
  echo '```'
} > "$out/comparison.md"
cat "$out/comparison.md"
