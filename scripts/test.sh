#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# Runs set-up if needed (packages, configure, build), then the whole test suite.
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR="${AAT_BUILD_DIR:-build}"
AAT_WERROR=ON scripts/setup.sh
# The sources as .clang-format says (STYLE.md); scripts/format.sh fixes them.
scripts/format.sh --check
ctest --test-dir "$BUILD_DIR" --output-on-failure -j"$(nproc)" "$@"
# A short run of the readers' fuzz targets (scripts/fuzz.sh; skipped without
# clang/libFuzzer): building and running add about 12 minutes on 2 cores.
# A fixed seed: the run tries the same inputs on every machine (at the same
# speed), so CI repeats the run checked before a submission instead of
# drawing new ones; the long runs (scripts/fuzz.sh 3600) explore.
AAT_FUZZ_SEED="${AAT_FUZZ_SEED:-1}" scripts/fuzz.sh "${AAT_FUZZ_SECONDS:-30}"
