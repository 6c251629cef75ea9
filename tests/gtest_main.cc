// SPDX-License-Identifier: BSD-3-Clause
// Shared test main: initialises logging and re-seeds the PRNG before each test
// (COLMAP util/gtest_main.cc, PoseLib test_rng.h).
#include <glog/logging.h>
#include <gtest/gtest.h>

#include <cstdlib>

namespace {
class ReseedListener : public ::testing::EmptyTestEventListener {
  void OnTestStart(const ::testing::TestInfo&) override { std::srand(42); }
};
}  // namespace

int main(int argc, char** argv) {
  google::InitGoogleLogging(argv[0]);
  FLAGS_logtostderr = true;
  FLAGS_minloglevel = google::GLOG_WARNING;
  ::testing::InitGoogleTest(&argc, argv);
  ::testing::UnitTest::GetInstance()->listeners().Append(new ReseedListener);
  return RUN_ALL_TESTS();
}
