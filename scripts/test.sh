#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# Runs set-up if needed (packages, configure, build), then the whole test
# suite, then a short run of the fuzz targets, then the unit tests built
# with the sanitizers.
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR="${AAT_BUILD_DIR:-build}"
# scripts/test.sh --sanitize [ctest args]: the whole suite built with
# AddressSanitizer and UndefinedBehaviorSanitizer (CMake AAT_SANITIZE) in
# build-sanitize; a sanitizer report (an invalid access, a leak, undefined
# behaviour) fails the test that caused it. -O1: builds in about half the
# time of -O3 and runs at about the same speed under the sanitizers. Without
# -Werror: GCC 12 warns falsely (-Wmaybe-uninitialized in std::regex) under
# -fsanitize.
if [ "${1:-}" = "--sanitize" ]; then
  shift
  SANITIZE_DIR="${AAT_SANITIZE_BUILD_DIR:-build-sanitize}"
  AAT_BUILD_DIR="$SANITIZE_DIR" AAT_WERROR=OFF \
    AAT_CMAKE_ARGS="-DAAT_SANITIZE=ON -DCMAKE_CXX_FLAGS_RELEASE=-O1" scripts/setup.sh
  export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1:detect_stack_use_after_return=1}"
  export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"
  exec ctest --test-dir "$SANITIZE_DIR" --output-on-failure -j"$(nproc)" "$@"
fi
# With Open MPI: the suite includes `mpirun -n 3 aat run` (integration/
# mpi_run_test).
AAT_MPI_PACKAGES=1 AAT_WERROR=ON scripts/setup.sh
# The sources as .clang-format says (STYLE.md); scripts/format.sh fixes them.
scripts/format.sh --check
ctest --test-dir "$BUILD_DIR" --output-on-failure -j"$(nproc)" "$@"
# A short run of the readers' fuzz targets (scripts/fuzz.sh; skipped without
# clang/libFuzzer): building and running add about 12 minutes on 2 cores.
# A fixed seed: the run tries the same inputs on every machine (at the same
# speed), so CI repeats the run checked before a submission instead of
# drawing new ones; the long runs (scripts/fuzz.sh 3600) explore.
AAT_FUZZ_SEED="${AAT_FUZZ_SEED:-1}" scripts/fuzz.sh "${AAT_FUZZ_SECONDS:-30}"
# The unit tests built with AddressSanitizer and UndefinedBehaviorSanitizer
# (the --sanitize branch above), but the four slowest, which run the code
# of the others on larger blocks (246, 245, 215 and 161 s under the
# sanitizers; the whole unit suite passes there too: scripts/test.sh
# --sanitize -L unit). Building takes about 17 minutes and the tests 5 on
# 2 cores. AAT_TEST_SANITIZE=0 leaves it out.
if [ "${AAT_TEST_SANITIZE:-1}" != 0 ]; then
  scripts/test.sh --sanitize -L unit -E \
    '^(matching/rendered_small_test|evaluation/fredrikstad_evaluation_test|adjustment/bundle_adjuster_test|adjustment/fredrikstad_test)$'
fi
