# SPDX-License-Identifier: BSD-3-Clause
# Benchmarks and data tools (not part of the tests).

# Rendering speed of simulation/renderer.h (megapixels per second).
add_executable(aat_render_bench render_bench.cc)
target_compile_options(aat_render_bench PRIVATE ${AAT_WARNING_FLAGS})
target_link_libraries(aat_render_bench PRIVATE aat_simulation)

# SIFT keypoints per megapixel of images (real vs rendered texture density).
add_executable(aat_sift_density sift_density.cc)
target_compile_options(aat_sift_density PRIVATE ${AAT_WARNING_FLAGS})
target_link_libraries(aat_sift_density PRIVATE ${OpenCV_LIBS})

# Makes simulation/data/autzen_reduced.jpg from PDAL's Autzen orthophoto.
add_executable(aat_prepare_texture prepare_texture.cc)
target_compile_options(aat_prepare_texture PRIVATE ${AAT_WARNING_FLAGS})
target_link_libraries(aat_prepare_texture PRIVATE ${OpenCV_LIBS})

# Bundle adjustment of a simulated 1,000-image block (time, memory, covariance).
add_executable(aat_ba_bench ba_bench.cc)
target_compile_options(aat_ba_bench PRIVATE ${AAT_WARNING_FLAGS})
target_link_libraries(aat_ba_bench PRIVATE aat_adjustment aat_io aat_simulation)

# BAL Ladybug problem: plain Ceres vs our adjustment engine.
add_executable(aat_bal_bench bal_bench.cc)
target_compile_options(aat_bal_bench PRIVATE ${AAT_WARNING_FLAGS})
target_link_libraries(aat_bal_bench PRIVATE aat_adjustment Ceres::ceres)

# Issue 6/7 benchmarks against COLMAP (bench/vs_colmap.sh): matches of a
# COLMAP-schema database against the simulator's truth, a COLMAP text model
# at the ICPs, and the GNSS priors written into COLMAP's database.
add_executable(aat_match_accuracy match_accuracy.cc)
target_compile_options(aat_match_accuracy PRIVATE ${AAT_WARNING_FLAGS})
target_link_libraries(aat_match_accuracy PRIVATE aat_simulation aat_matching aat_io)

add_executable(aat_model_accuracy model_accuracy.cc)
target_compile_options(aat_model_accuracy PRIVATE ${AAT_WARNING_FLAGS})
target_link_libraries(aat_model_accuracy PRIVATE aat_simulation aat_evaluation aat_io)

add_executable(aat_colmap_priors colmap_priors.cc)
target_compile_options(aat_colmap_priors PRIVATE ${AAT_WARNING_FLAGS})
target_link_libraries(aat_colmap_priors PRIVATE aat_matching aat_io SQLite::SQLite3)

# Feature extraction time per image (matching/features.h).
add_executable(aat_extract_bench extract_bench.cc)
target_compile_options(aat_extract_bench PRIVATE ${AAT_WARNING_FLAGS})
target_link_libraries(aat_extract_bench PRIVATE aat_matching)

# Monte Carlo of the stated precision against the simulator's truth
# (issue 12): RMS of (estimate - truth) / sigma per parameter over seeds.
add_executable(aat_precision_monte_carlo precision_monte_carlo.cc)
target_compile_options(aat_precision_monte_carlo PRIVATE ${AAT_WARNING_FLAGS})
target_link_libraries(aat_precision_monte_carlo PRIVATE aat_evaluation aat_io aat_simulation)

# Matching time per pair by search (guided, kd-tree, exhaustive) on the
# features of a workspace (issue 13).
add_executable(aat_match_bench match_bench.cc)
target_compile_options(aat_match_bench PRIVATE ${AAT_WARNING_FLAGS})
target_link_libraries(aat_match_bench PRIVATE aat_matching aat_io)

# aat's COLMAP export against COLMAP's own reconstruction (issue 13).
add_executable(aat_compare_with_colmap compare_with_colmap.cc)
target_compile_options(aat_compare_with_colmap PRIVATE ${AAT_WARNING_FLAGS})
target_link_libraries(aat_compare_with_colmap PRIVATE aat_io aat_orientation)

# Tie-point figures of COLMAP text models: aat's export beside COLMAP's.
add_executable(aat_model_stats model_stats.cc)
target_compile_options(aat_model_stats PRIVATE ${AAT_WARNING_FLAGS})
target_link_libraries(aat_model_stats PRIVATE aat_orientation aat_io)

# Inputs of the resource benchmark (scripts/resource_bench.sh): 100-megapixel
# images, 10,000 tiny images, a million GNSS/IMU rows.
add_executable(aat_resource_inputs resource_inputs.cc)
target_compile_options(aat_resource_inputs PRIVATE ${AAT_WARNING_FLAGS})
target_link_libraries(aat_resource_inputs PRIVATE aat_matching aat_core)
