// SPDX-License-Identifier: BSD-3-Clause
// The --control value of `aat adjust`, `aat run` and `aat evaluate`
// (ControlPointSelection, pipeline/adjustment_output.h).
#include "pipeline/adjustment_output.h"

#include <gtest/gtest.h>

#include <optional>
#include <set>
#include <string>

namespace aat {
namespace {

using Names = std::set<std::string>;

TEST(ControlPointSelection, AllIsEveryControlPoint) {
  EXPECT_EQ(ControlPointSelection("all"), std::nullopt);
}

TEST(ControlPointSelection, NoneIsTheEmptySet) {
  const std::optional<Names> none = ControlPointSelection("none");
  ASSERT_TRUE(none.has_value());
  EXPECT_TRUE(none->empty());
}

TEST(ControlPointSelection, CommaSeparatedNames) {
  EXPECT_EQ(ControlPointSelection("G1"), Names({"G1"}));
  EXPECT_EQ(ControlPointSelection("G1,G2,17"), Names({"G1", "G2", "17"}));
}

TEST(ControlPointSelection, EmptyItemsSkippedDuplicatesOnce) {
  EXPECT_EQ(ControlPointSelection(",G1,,G2,"), Names({"G1", "G2"}));
  EXPECT_EQ(ControlPointSelection("G1,G1,G2,G1"), Names({"G1", "G2"}));
  // Nothing but separators selects no point, as "none" does; so does "".
  EXPECT_EQ(ControlPointSelection(",,"), Names());
  EXPECT_EQ(ControlPointSelection(""), Names());
}

TEST(ControlPointSelection, NamesTakenVerbatim) {
  // Nothing is trimmed or case-folded (ground point names are case
  // sensitive and may contain inner blanks), and "all" / "none" are
  // keywords only alone. A name with a blank at an end matches no ground
  // point (the project readers trim their fields).
  EXPECT_EQ(ControlPointSelection("G1, G2"), Names({"G1", " G2"}));
  EXPECT_EQ(ControlPointSelection(" all"), Names({" all"}));
  EXPECT_EQ(ControlPointSelection("ALL"), Names({"ALL"}));
  EXPECT_EQ(ControlPointSelection("all,G1"), Names({"all", "G1"}));
  EXPECT_EQ(ControlPointSelection("none,G1"), Names({"none", "G1"}));
}

}  // namespace
}  // namespace aat
