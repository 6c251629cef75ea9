# SPDX-License-Identifier: BSD-3-Clause
aat_add_library(NAME aat_evaluation
  SRCS
    sensor_orientation_evaluation.h sensor_orientation_evaluation.cc
    y_parallax.h y_parallax.cc
    precision_against_truth.h precision_against_truth.cc
    plausibility.h plausibility.cc
    tie_point_report.h tie_point_report.cc
    footprints.h footprints.cc
  DEPS
    aat_core
    aat_adjustment
)

aat_add_test(NAME evaluation/y_parallax_test SRCS y_parallax_test.cc DEPS aat_evaluation)
aat_add_test(NAME evaluation/fredrikstad_evaluation_test
             SRCS fredrikstad_evaluation_test.cc
             DEPS aat_evaluation aat_io aat_simulation)
aat_add_test(NAME evaluation/precision_monte_carlo_test
             SRCS precision_monte_carlo_test.cc
             DEPS aat_evaluation)
aat_add_test(NAME evaluation/calibration_groups_test
             SRCS calibration_groups_test.cc
             DEPS aat_evaluation aat_io aat_simulation)
aat_add_test(NAME evaluation/plausibility_test
             SRCS plausibility_test.cc
             DEPS aat_evaluation)
aat_add_test(NAME evaluation/tie_point_report_test
             SRCS tie_point_report_test.cc
             DEPS aat_evaluation)
aat_add_test(NAME evaluation/footprints_test SRCS footprints_test.cc DEPS aat_evaluation)
