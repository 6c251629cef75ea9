# SPDX-License-Identifier: BSD-3-Clause
aat_add_library(NAME aat_evaluation
  SRCS
    y_parallax.h y_parallax.cc
  DEPS
    aat_core
)

aat_add_test(NAME evaluation/y_parallax_test SRCS y_parallax_test.cc DEPS aat_evaluation)
