# SPDX-License-Identifier: BSD-3-Clause
# Tie points: features, pairs from GNSS/IMU footprints, guided matching,
# verification, tracks, the COLMAP-schema workspace database, quality.

# FLANN's kd-tree search is header-only; only its serialization needs lz4.
# Debian's flann.pc drags in HDF5/MPI flags we do not need, so the headers and
# lz4 are found directly and wrapped in the target DESIGN.md names.
if(NOT TARGET flann::flann_cpp)
  find_path(FLANN_INCLUDE_DIR flann/flann.hpp REQUIRED)
  find_library(LZ4_LIBRARY lz4 REQUIRED)
  add_library(flann::flann_cpp INTERFACE IMPORTED)
  set_target_properties(flann::flann_cpp PROPERTIES
    INTERFACE_INCLUDE_DIRECTORIES "${FLANN_INCLUDE_DIR}"
    INTERFACE_LINK_LIBRARIES "${LZ4_LIBRARY}")
endif()
find_package(GDAL CONFIG REQUIRED)

aat_add_library(NAME aat_matching
  SRCS
    area_matching.h area_matching.cc
    colmap_import.h colmap_import.cc
    database.h database.cc
    descriptor_dots.h descriptor_dots.cc descriptor_dots_kernel.inc
    exhaustive_search.h exhaustive_search.cc
    feature_types.h
    features.h features.cc
    heading_check.h heading_check.cc
    matcher.h matcher.cc
    pairs.h pairs.cc
    point_grid.h
    progress.h progress.cc
    tiepoint_quality.h tiepoint_quality.cc
    tracks.h tracks.cc
    union_find.h
    track_completion.h track_completion.cc
    track_footprint.h
    workspace.h workspace.cc
    remote_stages.h remote_stages.cc
  DEPS
    aat_core
    ${OpenCV_LIBS}
    flann::flann_cpp
    GDAL::GDAL
    SQLite::SQLite3
    Threads::Threads
)
# The exhaustive search's dot products also for AVX2 + FMA, chosen at run
# time (descriptor_dots.h).
include(CheckCXXCompilerFlag)
check_cxx_compiler_flag("-mavx2 -mfma" AAT_COMPILER_HAS_AVX2)
if(AAT_COMPILER_HAS_AVX2 AND CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64|amd64")
  target_sources(aat_matching PRIVATE descriptor_dots_avx2.cc)
  set_source_files_properties(descriptor_dots_avx2.cc PROPERTIES
    COMPILE_OPTIONS "-mavx2;-mfma")
  set_source_files_properties(descriptor_dots.cc PROPERTIES
    COMPILE_DEFINITIONS AAT_HAVE_AVX2_DOTS)
endif()

aat_add_test(NAME matching/progress_test SRCS progress_test.cc DEPS aat_matching)
aat_add_test(NAME matching/features_test SRCS features_test.cc synthetic_views.h DEPS aat_matching)
aat_add_test(NAME matching/descriptor_dots_test SRCS descriptor_dots_test.cc DEPS aat_matching)
aat_add_test(NAME matching/exhaustive_search_test SRCS exhaustive_search_test.cc DEPS aat_matching)
aat_add_test(NAME matching/matcher_test SRCS matcher_test.cc synthetic_views.h DEPS aat_matching)
aat_add_test(NAME matching/remote_stages_test SRCS remote_stages_test.cc synthetic_views.h DEPS aat_matching)
aat_add_test(NAME matching/tracks_test SRCS tracks_test.cc DEPS aat_matching)
aat_add_test(NAME matching/area_matching_test SRCS area_matching_test.cc synthetic_views.h DEPS aat_matching)
aat_add_test(NAME matching/track_completion_test SRCS track_completion_test.cc DEPS aat_matching)
aat_add_test(NAME matching/heading_check_test SRCS heading_check_test.cc DEPS aat_matching)
aat_add_test(NAME matching/pairs_test SRCS pairs_test.cc DEPS aat_matching)
aat_add_test(NAME matching/colmap_import_test SRCS colmap_import_test.cc DEPS aat_matching)
aat_add_test(NAME matching/database_test SRCS database_test.cc synthetic_views.h DEPS aat_matching)
aat_add_test(NAME matching/tiepoint_quality_test SRCS tiepoint_quality_test.cc DEPS aat_matching)
aat_add_test(NAME matching/cli_test SRCS cli_test.cc synthetic_views.h DEPS aat_matching)
aat_add_test(NAME matching/workspace_test SRCS workspace_test.cc synthetic_views.h DEPS aat_matching)

# Issue 6 Must show on the rendered preset rendered-small (simulate + extract
# + pairs + match + tracks against the truth; about 1-2 min on 2 cores).
aat_add_test(NAME matching/rendered_small_test SRCS rendered_small_test.cc DEPS aat_matching aat_simulation aat_io TIMEOUT 600)
