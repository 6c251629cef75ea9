#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# The main job end to end on a built-in example: installs and builds (via
# setup.sh), simulates the rendered-small block (18 rendered aerial images of
# a textured terrain with GNSS/IMU, GCPs, ICPs and ground truth), runs
# `aat run` on it (SIFT tie points, GNSS/IMU-guided matching, tracks,
# integrated adjustment with self-calibration set 9, DSO vs ISO evaluation,
# COLMAP export) and prints the headline figures and where the report is.
#   scripts/demo.sh [OUT_DIR]      (default: ./demo)
# The seed's Fredrikstad tables: scripts/reproduce_seed.sh.
set -euo pipefail
cd "$(dirname "$0")/.."
OUT="${1:-demo}"
BUILD_DIR="${AAT_BUILD_DIR:-build}"
start=$(date +%s)
scripts/setup.sh
AAT="$BUILD_DIR/pipeline/aat"

echo "== simulate: the rendered-small block with ground truth"
"$AAT" simulate --preset rendered-small --seed 1 --out "$OUT/sim"
echo "== aat run: tie points, integrated adjustment (set 9), evaluation"
"$AAT" run "$OUT/sim/rendered-small/project.yaml" --calibration 9 \
  --out "$OUT/run" | tee "$OUT/run.log"
echo
echo "Summary: $OUT/run/summary.yaml; truth of the calibration: $OUT/sim/rendered-small/truth/calibration.yaml"
echo "Report: $OUT/run/report/report.html (figures: $OUT/run/report/report.json)"
echo "Demo took $(( $(date +%s) - start )) s"
