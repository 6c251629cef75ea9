# SPDX-License-Identifier: BSD-3-Clause
aat_add_library(NAME aat_adjustment
  SRCS
    bundle_adjuster.h bundle_adjuster.cc
    parameter_groups.cc
    adjustment_state.h adjustment_state.cc
    adjustment_setup.h adjustment_setup.cc
    initial_values.h initial_values.cc
    adjustment_problem.h adjustment_problem.cc
    normal_analysis.h normal_analysis.cc
    blunder_detection.h blunder_detection.cc
    adjustment_result.h adjustment_result.cc
    cost_functors.h
    reprojection_cost_function.h reprojection_cost_function.cc
    intersection.h intersection.cc
    reduced_normals.h reduced_normals.cc
  DEPS
    aat_core
    Ceres::ceres
)

aat_add_test(NAME adjustment/cost_functors_test SRCS cost_functors_test.cc DEPS aat_adjustment)
aat_add_test(NAME adjustment/intersection_test SRCS intersection_test.cc DEPS aat_adjustment)
aat_add_test(NAME adjustment/reduced_normals_test SRCS reduced_normals_test.cc DEPS aat_adjustment)
aat_add_test(NAME adjustment/bundle_adjuster_test SRCS bundle_adjuster_test.cc DEPS aat_adjustment)
# Acceptance tests of issue 4 on the simulator's fredrikstad preset.
aat_add_test(NAME adjustment/fredrikstad_test SRCS fredrikstad_test.cc
             DEPS aat_adjustment aat_io aat_simulation)
aat_add_test(NAME adjustment/adjustment_steps_test SRCS adjustment_steps_test.cc DEPS aat_adjustment)
