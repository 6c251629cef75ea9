# SPDX-License-Identifier: BSD-3-Clause
# libFuzzer targets of the input readers, one per format (AAT_FUZZ=ON with
# clang; scripts/fuzz.sh builds and runs them). The libraries are built with
# the instrumentation the top CMakeLists.txt adds under AAT_FUZZ.

add_library(aat_fuzz_util STATIC fuzz_util.h fuzz_util.cc)
target_compile_options(aat_fuzz_util PRIVATE ${AAT_WARNING_FLAGS})
target_link_libraries(aat_fuzz_util PUBLIC aat_core)

# aat_add_fuzzer(NAME fuzz_x SRCS x.cc DEPS aat_io): an executable with
# libFuzzer's main.
function(aat_add_fuzzer)
  cmake_parse_arguments(ARG "" "NAME" "SRCS;DEPS" ${ARGN})
  add_executable(${ARG_NAME} ${ARG_SRCS})
  target_compile_options(${ARG_NAME} PRIVATE ${AAT_WARNING_FLAGS})
  target_link_libraries(${ARG_NAME} PRIVATE ${ARG_DEPS} aat_fuzz_util)
  target_link_options(${ARG_NAME} PRIVATE -fsanitize=fuzzer)
  set_property(GLOBAL APPEND PROPERTY AAT_FUZZ_TARGETS ${ARG_NAME})
endfunction()

aat_add_fuzzer(NAME fuzz_project_yaml SRCS fuzz_project_yaml.cc DEPS aat_io)
aat_add_fuzzer(NAME fuzz_gnss_imu_csv SRCS fuzz_gnss_imu_csv.cc DEPS aat_io)
aat_add_fuzzer(NAME fuzz_ground_points_csv SRCS fuzz_ground_points_csv.cc DEPS aat_io)
aat_add_fuzzer(NAME fuzz_image_measurements_csv SRCS fuzz_image_measurements_csv.cc
               DEPS aat_io)
aat_add_fuzzer(NAME fuzz_tie_measurements_csv SRCS fuzz_tie_measurements_csv.cc
               DEPS aat_io)
aat_add_fuzzer(NAME fuzz_gcp_list SRCS fuzz_gcp_list.cc DEPS aat_io)
aat_add_fuzzer(NAME fuzz_geo_file SRCS fuzz_geo_file.cc DEPS aat_io)
aat_add_fuzzer(NAME fuzz_calibration_yaml SRCS fuzz_calibration_yaml.cc DEPS aat_io)
aat_add_fuzzer(NAME fuzz_orientation_table SRCS fuzz_orientation_table.cc DEPS aat_io)
aat_add_fuzzer(NAME fuzz_tiepoints_object_csv SRCS fuzz_tiepoints_object_csv.cc
               DEPS aat_io)
aat_add_fuzzer(NAME fuzz_exif SRCS fuzz_exif.cc DEPS aat_io)
aat_add_fuzzer(NAME fuzz_colmap_text_model SRCS fuzz_colmap_text_model.cc DEPS aat_io)
# Two readers are a few files of large libraries; those files are compiled
# into their targets, so that the fuzz build (in CI, scripts/test.sh) does
# not build the rest of aat_matching (features, matching: OpenCV) and
# aat_adjustment (Ceres): the COLMAP database reader and its import, and the
# calibration-groups parser (pipeline/) with the named sets it starts from.
aat_add_fuzzer(NAME fuzz_colmap_import
               SRCS fuzz_colmap_import.cc
                    ${PROJECT_SOURCE_DIR}/matching/colmap_import.cc
                    ${PROJECT_SOURCE_DIR}/matching/database.cc
               DEPS aat_core opencv_core SQLite::SQLite3)
aat_add_fuzzer(NAME fuzz_calibration_groups
               SRCS fuzz_calibration_groups.cc
                    ${PROJECT_SOURCE_DIR}/pipeline/calibration_groups.cc
                    ${PROJECT_SOURCE_DIR}/adjustment/parameter_groups.cc
               DEPS aat_core Ceres::ceres yaml-cpp)

# `ninja fuzz_all` builds every target above.
get_property(aat_fuzz_targets GLOBAL PROPERTY AAT_FUZZ_TARGETS)
add_custom_target(fuzz_all DEPENDS ${aat_fuzz_targets})
