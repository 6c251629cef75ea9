// SPDX-License-Identifier: BSD-3-Clause
#include "io/json_writer.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <limits>
#include <sstream>

namespace aat {
namespace {

std::string Strip(std::string s) {
  s.erase(std::remove(s.begin(), s.end(), '\n'), s.end());
  return s;
}

TEST(JsonWriter, Nominal) {
  std::ostringstream out;
  JsonWriter json(&out);
  json.BeginObject();
  json.Key("a").Value(1);
  json.Key("b").BeginArray().Value(0.5).Value("x\"y").Null().EndArray();
  json.Key("v").Value(Eigen::Vector3d(1, 2, 3));
  json.Key("nan").Value(std::numeric_limits<double>::quiet_NaN());
  json.EndObject();
  EXPECT_EQ(Strip(out.str()),
            R"({"a":1,"b":[0.5,"x\"y",null],"v":[1,2,3],"nan":null})");
}

TEST(JsonWriter, ValueWithoutKeyThrows) {
  std::ostringstream out;
  JsonWriter json(&out);
  json.BeginObject();
  EXPECT_THROW(json.Value(1), std::invalid_argument);
}

TEST(JsonWriter, RoundTripPrecision) {
  std::ostringstream out;
  JsonWriter json(&out);
  json.BeginArray().Value(0.1 + 0.2).EndArray();
  EXPECT_EQ(std::stod(out.str().substr(1)), 0.1 + 0.2);
}

}  // namespace
}  // namespace aat
