# SPDX-License-Identifier: BSD-3-Clause
aat_add_library(NAME aat_io
  SRCS
    project_io.h project_io.cc
  DEPS
    aat_core
    yaml-cpp
    exiv2lib
)
