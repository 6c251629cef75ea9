// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// Helpers of the tests of the project's per-format readers
// (io/*_reader_test.cc, project_yaml_test.cc, csv_position_test.cc,
// csv_test.cc).

#include "core/logging.h"
#include "core/scene.h"
#include "tests/test_projects.h"

#include <gtest/gtest.h>

#include <string>

namespace aat::testing {

// Runs `fn`, expects exactly one InputError and returns its message (a
// test failure and "" when it throws none).
template <typename Fn>
std::string InputErrorOf(Fn fn) {
  try {
    fn();
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no InputError";
  return "";
}

// Camera 1 (c = 10 mm, 1000 x 800 px of 0.01 mm) and two images of it,
// a.jpg and b.jpg (ids 1 and 2).
inline Project TwoImageProject() {
  return OneCameraProject(1000, 800, 10.0, {"a.jpg", "b.jpg"});
}

}  // namespace aat::testing
