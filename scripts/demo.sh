#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# The main job end to end on a built-in example: installs and builds (via
# setup.sh), simulates the seed's Fredrikstad flights, calibrates the
# GNSS/IMU/camera system on both calibration flights (set 9), evaluates direct
# vs integrated sensor orientation on the test block, and prints the
# headline figures and where the report is.
#   scripts/demo.sh [OUT_DIR]      (default: ./demo)
set -euo pipefail
cd "$(dirname "$0")/.."
OUT="${1:-demo}"
BUILD_DIR="${AAT_BUILD_DIR:-build}"
start=$(date +%s)
scripts/setup.sh
AAT="$BUILD_DIR/pipeline/aat"

echo "== simulate: the seed's Fredrikstad flights with ground truth"
"$AAT" simulate --preset fredrikstad --seed 1 --out "$OUT/sim"
echo "== adjust: system calibration from both calibration flights, set 9"
"$AAT" adjust "$OUT/sim/cal_both/project.yaml" --calibration 9 --control all \
  --out "$OUT/calibration"
echo "== evaluate: DSO vs ISO on the test block with that calibration"
"$AAT" evaluate "$OUT/sim/test5000/project.yaml" \
  --calibration "$OUT/calibration/calibration.yaml" --out "$OUT/evaluation"
echo
echo "Report: $OUT/evaluation/report.html (figures: $OUT/evaluation/report.json)"
echo "Demo took $(( $(date +%s) - start )) s"
