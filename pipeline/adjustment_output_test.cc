// SPDX-License-Identifier: BSD-3-Clause
// The --control value of `aat adjust`, `aat run` and `aat evaluate`
// (ControlPointSelection, pipeline/adjustment_output.h), against a project
// of hand-made ground points.
#include "pipeline/adjustment_output.h"

#include <gtest/gtest.h>

#include <optional>
#include <set>
#include <stdexcept>
#include <string>

namespace aat {
namespace {

using Names = std::set<std::string>;

// Control points G1, G2, 17, "G 3" (an inner blank) and check point C1.
Project GroundPoints() {
  Project project;
  for (const char* name : {"G1", "G2", "17", "G 3", "C1"}) {
    GroundPoint point;
    point.point_id = static_cast<PointId>(project.ground_points.size() + 1);
    point.name = name;
    point.role = std::string(name) == "C1" ? GroundPointRole::CHECK
                                           : GroundPointRole::CONTROL;
    project.ground_points.push_back(point);
  }
  return project;
}

std::optional<Names> Select(const std::string& control) {
  return ControlPointSelection(control, GroundPoints());
}

std::string ErrorOf(const std::string& control) {
  try {
    Select(control);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  ADD_FAILURE() << "no error for --control '" << control << "'";
  return "";
}

TEST(ControlPointSelection, AllIsEveryControlPoint) {
  EXPECT_EQ(Select("all"), std::nullopt);
  EXPECT_EQ(Select(" all "), std::nullopt);
}

TEST(ControlPointSelection, NoneIsTheEmptySet) {
  const std::optional<Names> none = Select("none");
  ASSERT_TRUE(none.has_value());
  EXPECT_TRUE(none->empty());
}

TEST(ControlPointSelection, CommaSeparatedNames) {
  EXPECT_EQ(Select("G1"), Names({"G1"}));
  EXPECT_EQ(Select("G1,G2,17"), Names({"G1", "G2", "17"}));
}

TEST(ControlPointSelection, EmptyItemsSkippedDuplicatesOnce) {
  EXPECT_EQ(Select(",G1,,G2,"), Names({"G1", "G2"}));
  EXPECT_EQ(Select("G1,G1,G2,G1"), Names({"G1", "G2"}));
  // Nothing but separators selects no point, as "none" does; so does "".
  EXPECT_EQ(Select(",,"), Names());
  EXPECT_EQ(Select(""), Names());
}

TEST(ControlPointSelection, NamesTrimmedAtTheirEndsOnly) {
  // As the project readers trim their fields; inner blanks stay, case
  // matters.
  EXPECT_EQ(Select("G1, G2 ,\t17"), Names({"G1", "G2", "17"}));
  EXPECT_EQ(Select(" G 3 "), Names({"G 3"}));
  EXPECT_NE(ErrorOf("g1"), "");
  EXPECT_NE(ErrorOf("G3"), "");
}

TEST(ControlPointSelection, KeywordsOnlyAlone) {
  EXPECT_EQ(ErrorOf("all,G1"),
            "--control: 'all' is no ground point of the project");
  EXPECT_EQ(ErrorOf("none,G1"),
            "--control: 'none' is no ground point of the project");
  EXPECT_EQ(ErrorOf("ALL"),
            "--control: 'ALL' is no ground point of the project");
}

TEST(ControlPointSelection, UnknownNamesAndCheckPointsRefused) {
  EXPECT_EQ(ErrorOf("G1,G9"),
            "--control: 'G9' is no ground point of the project");
  EXPECT_EQ(ErrorOf("C1"),
            "--control: 'C1' is a check point (check points never enter an "
            "adjustment)");
}

}  // namespace
}  // namespace aat
