# SPDX-License-Identifier: BSD-3-Clause
# Initial orientation from the images alone (incremental structure from
# motion on the verified matches) and its datum (similarity to GNSS or GCPs).
aat_add_library(NAME aat_orientation
  SRCS
    image_orientation.h image_orientation.cc
    datum.h datum.cc
    model_comparison.h model_comparison.cc
  DEPS
    aat_core
    aat_io
    aat_matching
    Ceres::ceres
    ${OpenCV_LIBS}
)

aat_add_test(NAME orientation/image_orientation_test
             SRCS image_orientation_test.cc DEPS aat_orientation)
aat_add_test(NAME orientation/model_comparison_test
             SRCS model_comparison_test.cc DEPS aat_orientation)
