#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# Builds the libFuzzer targets of the input readers (fuzz/, clang with
# AAT_FUZZ=ON) and runs each for SECONDS, one after the other, on a copy of
# its corpus fuzz/corpus/<target> with its dictionary fuzz/dict/<format>.dict.
# Prints a table (target, executions, wall time, crashes) and fails when any
# target found a crash, hang or out-of-memory; the inputs are kept in
# <build dir>/fuzz-run/<target>/findings/. Exits 0 ("skipped") when clang or
# libFuzzer is absent.
#   scripts/fuzz.sh [SECONDS]           default 60 s per target
#   AAT_FUZZ_BUILD_DIR=dir scripts/fuzz.sh
#   AAT_FUZZ_TARGETS="fuzz_gcp_list fuzz_geo_file" scripts/fuzz.sh 10
#   AAT_FUZZ_SEED=1 scripts/fuzz.sh 30   the same inputs on every run (CI)
# Reproduce a finding: <build dir>/fuzz/<target> <input file>.
set -euo pipefail
cd "$(dirname "$0")/.."
SECONDS_PER_TARGET="${1:-60}"
BUILD_DIR="${AAT_FUZZ_BUILD_DIR:-build-fuzz}"
CXX_FUZZ="${AAT_FUZZ_CXX:-clang++}"

# target, dictionary, -max_len (bytes): a few times the largest plausible
# file of the format that still exercises every branch.
TARGETS=(
  "fuzz_project_yaml project_yaml 4096"
  "fuzz_gnss_imu_csv gnss_imu_csv 4096"
  "fuzz_ground_points_csv ground_points_csv 4096"
  "fuzz_image_measurements_csv image_measurements_csv 4096"
  "fuzz_tie_measurements_csv image_measurements_csv 4096"
  "fuzz_gcp_list gcp_list 4096"
  "fuzz_geo_file geo_file 4096"
  "fuzz_calibration_yaml calibration_yaml 4096"
  "fuzz_calibration_groups calibration_groups 2048"
  "fuzz_orientation_table orientation_table 4096"
  "fuzz_tiepoints_object_csv tiepoints_object_csv 4096"
  "fuzz_exif exif 8192"
  "fuzz_colmap_text_model colmap_text_model 4096"
  "fuzz_colmap_import colmap_import 16384"
)

# libFuzzer is in Debian's libclang-rt-14-dev (pulled in by clang).
probe_dir="$(mktemp -d)"
# The targets write each input to a file (fuzz/fuzz_util.h); in memory where
# possible: SQLite's syncs on disk made fuzz_colmap_import 12 times slower.
scratch_parent=/dev/shm
[ -d "$scratch_parent" ] && [ -w "$scratch_parent" ] || scratch_parent="${TMPDIR:-/tmp}"
scratch_dir="$(mktemp -d "$scratch_parent/aat-fuzz.XXXXXX")"
trap 'rm -rf "$probe_dir" "$scratch_dir"' EXIT
printf 'extern "C" int LLVMFuzzerTestOneInput(const unsigned char*, unsigned long) { return 0; }\n' \
  > "$probe_dir/probe.cc"
if ! command -v "$CXX_FUZZ" > /dev/null 2>&1 ||
  ! "$CXX_FUZZ" -fsanitize=fuzzer,address,undefined "$probe_dir/probe.cc" \
    -o "$probe_dir/probe" > /dev/null 2>&1; then
  echo "fuzz.sh: skipped: $CXX_FUZZ with libFuzzer not found (Debian packages clang, libclang-rt-14-dev)"
  exit 0
fi

start_build=$(date +%s)
mkdir -p "$BUILD_DIR"
cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_CXX_COMPILER="$CXX_FUZZ" \
  -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -gline-tables-only" \
  -DAAT_FUZZ=ON -DAAT_BUILD_TESTS=OFF > "$BUILD_DIR/configure.log" 2>&1 || {
  cat "$BUILD_DIR/configure.log" >&2
  exit 1
}
cmake --build "$BUILD_DIR" --target fuzz_all -j"$(nproc)"
build_s=$(($(date +%s) - start_build))

selected="${AAT_FUZZ_TARGETS:-}"
run_root="$BUILD_DIR/fuzz-run"
rows=()
failed=()
start_run=$(date +%s)
for entry in "${TARGETS[@]}"; do
  read -r target dict max_len <<< "$entry"
  if [ -n "$selected" ] && [[ " $selected " != *" $target "* ]]; then
    continue
  fi
  work="$run_root/$target"
  rm -rf "$work"
  mkdir -p "$work/corpus" "$work/findings"
  # A scratch copy: libFuzzer adds the inputs it finds to its corpus folder.
  cp fuzz/corpus/"$target"/* "$work/corpus/"
  t0=$(date +%s.%N)
  status=0
  # The readers' glog warnings would cost more than the reading.
  TMPDIR="$scratch_dir" GLOG_minloglevel=2 "$BUILD_DIR/fuzz/$target" -max_total_time="$SECONDS_PER_TARGET" \
    ${AAT_FUZZ_SEED:+-seed="$AAT_FUZZ_SEED"} -timeout=10 -rss_limit_mb=2048 -max_len="$max_len" \
    -dict="fuzz/dict/$dict.dict" -artifact_prefix="$work/findings/" \
    -print_final_stats=1 -close_fd_mask=1 "$work/corpus" \
    > "$work/log.txt" 2>&1 || status=$?
  wall=$(awk -v a="$t0" -v b="$(date +%s.%N)" 'BEGIN { print b - a }')
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$work/log.txt" | tail -1)
  crashes=$(find "$work/findings" -type f | wc -l)
  if [ "$status" -ne 0 ] && [ "$crashes" -eq 0 ]; then
    crashes=1  # died without leaving an input (see the log)
  fi
  rows+=("$(printf '%-30s %12s %9.1f %8d' "$target" "${execs:-?}" "$wall" "$crashes")")
  if [ "$crashes" -ne 0 ]; then
    failed+=("$target: $work/log.txt, inputs in $work/findings/")
  fi
done
run_s=$(($(date +%s) - start_run))

printf '%-30s %12s %9s %8s\n' target executions wall_s crashes
printf '%s\n' "${rows[@]}"
echo "fuzz.sh: build ${build_s} s, runs ${run_s} s, ${SECONDS_PER_TARGET} s per target, nproc $(nproc)"
if [ ${#failed[@]} -gt 0 ]; then
  echo "fuzz.sh: findings:" >&2
  printf '  %s\n' "${failed[@]}" >&2
  exit 1
fi
echo "fuzz.sh: no findings"
