#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# Resource benchmark of issue 14: peak memory (/usr/bin/time -v), wall time
# and outcome of aat on inputs far from the ordinary (bench/
# resource_inputs.cc):
#   - `aat run` on two 100-megapixel images;
#   - `aat extract`, `aat pairs`, `aat match` on 10,000 images of 64 x 48
#     px, `aat run` on 400 of them (AAT_RESOURCE_TINY_RUN);
#   - `aat georef` on a GNSS/IMU file of a million rows;
#   - `aat extract --max-features 2000000000` on the 100-megapixel images.
# Prints a markdown table. Scratch in a temporary folder (AAT_RESOURCE_DIR
# to keep it), removed at the end; AAT_RESOURCE_CASES="big tiny gnss" (the
# default) selects the inputs.
#   scripts/resource_bench.sh [BUILD_DIR]
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR="${1:-build}"
AAT="$BUILD_DIR/pipeline/aat"
INPUTS="$BUILD_DIR/bench/aat_resource_inputs"
for exe in "$AAT" "$INPUTS"; do
  [ -x "$exe" ] || { echo "resource_bench.sh: $exe not built (scripts/setup.sh)"; exit 1; }
done
[ -x /usr/bin/time ] || { echo "resource_bench.sh: /usr/bin/time missing (Debian package time)"; exit 1; }
if [ -n "${AAT_RESOURCE_DIR:-}" ]; then
  WORK="$AAT_RESOURCE_DIR"
  mkdir -p "$WORK"
else
  WORK="$(mktemp -d)"
  trap 'rm -rf "$WORK"' EXIT
fi
RUN_FLAGS="--no-html --calibration 0 --terrain-height 0 --terrain-range 50"

rows=()
# measure NAME OUTPUT_DIR COMMAND...: one table row.
measure() {
  local name="$1" out="$2"
  shift 2
  local file="${name//[^A-Za-z0-9]/_}"
  local log="$WORK/$file.log" timing="$WORK/$file.time"
  local rc=0
  /usr/bin/time -v -o "$timing" "$@" > "$log" 2>&1 || rc=$?
  local rss_kb wall
  rss_kb=$(awk -F': ' '/Maximum resident set size/ {print $2}' "$timing")
  wall=$(awk -F': ' '/Elapsed \(wall clock\)/ {print $2}' "$timing")
  local outcome signal
  signal=$(awk -F'signal ' '/Command terminated by signal/ {print $2}' "$timing")
  if [ "$rc" -eq 0 ]; then
    outcome="$(grep -E '^(run|georef|extract|pairs|match):|images oriented' "$log" | tail -1 | cut -c1-150 || true)"
  elif [ -n "$signal" ]; then
    outcome="killed by signal $signal"
  else
    outcome="exit $rc: $(grep -E 'error' "$log" | tail -1 | cut -c1-150 || true)"
  fi
  rows+=("| $name | $((rss_kb / 1024)) | $wall | ${outcome//|//} |")
  echo "resource_bench: $name: $((rss_kb / 1024)) MB, $wall, rc $rc" >&2
}

CASES=" ${AAT_RESOURCE_CASES:-big tiny gnss} "
if [[ "$CASES" == *" big "* ]]; then
"$INPUTS" big-images "$WORK/big" 100 > /dev/null
measure "aat run, 2 images of 100 MP" "$WORK/big/out" \
  "$AAT" run "$WORK/big/project.yaml" --out "$WORK/big/out" $RUN_FLAGS
measure "aat extract --max-features 2000000000, 2 images of 100 MP" "" \
  "$AAT" extract "$WORK/big/project.yaml" --workspace "$WORK/big/ws_max" \
  --max-features 2000000000
rm -rf "$WORK/big"
fi

# 10,000 tiny images: the tie-point stages one by one; the whole run on
# TINY_RUN of them (default 400; 1000 reached the dense analysis of the
# normal matrix, see docs/benchmarks.md).
if [[ "$CASES" == *" tiny "* ]]; then
"$INPUTS" tiny-images "$WORK/tiny" 10000 > /dev/null
measure "aat extract, 10000 images of 64 x 48 px" "" \
  "$AAT" extract "$WORK/tiny/project.yaml" --workspace "$WORK/tiny/ws"
measure "aat pairs, 10000 images of 64 x 48 px" "" \
  "$AAT" pairs "$WORK/tiny/project.yaml" --workspace "$WORK/tiny/ws" \
  --terrain-height 0
measure "aat match, 10000 images of 64 x 48 px" "" \
  "$AAT" match "$WORK/tiny/project.yaml" --workspace "$WORK/tiny/ws" \
  --terrain-height 0
rm -rf "$WORK/tiny"
TINY_RUN="${AAT_RESOURCE_TINY_RUN:-400}"
"$INPUTS" tiny-images "$WORK/tiny_run" "$TINY_RUN" > /dev/null
measure "aat run, $TINY_RUN images of 64 x 48 px" "" \
  "$AAT" run "$WORK/tiny_run/project.yaml" --out "$WORK/tiny_run/out" $RUN_FLAGS
rm -rf "$WORK/tiny_run"
fi

if [[ "$CASES" == *" gnss "* ]]; then
"$INPUTS" gnss-rows "$WORK/gnss" 1000000 > /dev/null
measure "aat georef, 1000000 GNSS/IMU rows" "$WORK/gnss/out" \
  "$AAT" georef "$WORK/gnss/project.yaml" --out "$WORK/gnss/out"
rm -rf "$WORK/gnss"
fi

echo "machine: $(nproc) cores, $(awk '/MemTotal/ {printf "%.0f GiB", $2 / 1048576}' /proc/meminfo)"
echo "| input | peak memory, MB | wall time | outcome |"
echo "|---|---|---|---|"
printf '%s\n' "${rows[@]}"
