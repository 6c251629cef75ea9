// SPDX-License-Identifier: BSD-3-Clause
#include "io/csv.h"

#include "core/logging.h"
#include "io/reader_test_utils.h"
#include "tests/test_utils.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <clocale>
#include <limits>

namespace aat {
namespace {

using ::testing::HasSubstr;

using testing::InputErrorOf;

TEST(ParseFiniteDouble, Nominal) {
  double v = 0.0;
  EXPECT_TRUE(ParseFiniteDouble("1.5", &v));
  EXPECT_EQ(v, 1.5);
  EXPECT_TRUE(ParseFiniteDouble(" -2e3 ", &v));
  EXPECT_EQ(v, -2000.0);
  EXPECT_TRUE(ParseFiniteDouble("+0.25", &v));  // DJI writes "+0.25"
  EXPECT_EQ(v, 0.25);
}

TEST(ParseFiniteDouble, RejectsNonNumbers) {
  double v = 7.0;
  for (const char* text : {"",
                           "abc",
                           "1,5",
                           "1.5x",
                           "nan",
                           "NaN",
                           "inf",
                           "-inf",
                           "++1",
                           "1e999",
                           "0x10"}) {
    EXPECT_FALSE(ParseFiniteDouble(text, &v)) << text;
  }
  EXPECT_EQ(v, 7.0);  // untouched on failure
}

TEST(ParseFiniteDouble, IgnoresProcessLocale) {
  // A German locale uses ',' as the decimal separator; if installed, the
  // parser must still read '.' (classic locale) only.
  const char* old = std::setlocale(LC_NUMERIC, nullptr);
  const std::string saved = old ? old : "C";
  std::setlocale(LC_NUMERIC, "de_DE.UTF-8");
  double v = 0.0;
  EXPECT_TRUE(ParseFiniteDouble("1.25", &v));
  EXPECT_EQ(v, 1.25);
  EXPECT_EQ(FormatDouble(1.25), "1.25");
  std::setlocale(LC_NUMERIC, saved.c_str());
}

TEST(FormatDouble, RoundTripsExactly) {
  for (const double value : {0.1,
                             1.0 / 3.0,
                             -123456.789012345678,
                             6.02e23,
                             std::numeric_limits<double>::denorm_min()}) {
    double back = 0.0;
    ASSERT_TRUE(ParseFiniteDouble(FormatDouble(value), &back));
    EXPECT_EQ(back, value);
  }
}

TEST(SplitCsvLine, Quotes) {
  std::vector<std::string> fields;
  ASSERT_TRUE(SplitCsvLine(" a , \"b, c\" ,\"d\"\"e\",", &fields));
  EXPECT_THAT(fields, ::testing::ElementsAre("a", "b, c", "d\"e", ""));
  EXPECT_FALSE(SplitCsvLine("a,\"b", &fields));
  EXPECT_EQ(QuoteCsvField("x,y"), "\"x,y\"");
  EXPECT_EQ(QuoteCsvField("plain"), "plain");
}

TEST(CsvTable, Nominal) {
  testing::TempDir dir;
  const std::string path = dir / "t.csv";
  testing::WriteTextFile(path,
                         "\xEF\xBB\xBF# comment\n\nname,value\r\n"
                         "a,1.5\n# skipped\nb,\n");
  const CsvTable table = CsvTable::Read(path, {"name", "value"});
  ASSERT_EQ(table.NumRows(), 2u);
  EXPECT_EQ(table.header_line(), 3);
  EXPECT_EQ(table.LineOf(0), 4);
  EXPECT_EQ(table.LineOf(1), 6);
  EXPECT_EQ(table.GetString(0, "name"), "a");
  EXPECT_EQ(table.GetDouble(0, "value"), 1.5);
  EXPECT_FALSE(table.GetOptionalDouble(1, "value").has_value());
  EXPECT_FALSE(table.HasColumn("other"));
}

TEST(CsvTable, Errors) {
  testing::TempDir dir;
  const std::string path = dir / "t.csv";
  const auto read_value = [&](const std::string& text) {
    return InputErrorOf([&]() {
      testing::WriteTextFile(path, text);
      const CsvTable table = CsvTable::Read(path, {"name", "value"});
      for (size_t r = 0; r < table.NumRows(); ++r) table.GetDouble(r, "value");
    });
  };
  // Wrong column count: line 3 has one field, 'value' is the first missing.
  EXPECT_THAT(read_value("name,value\na,1\nb\n"),
              HasSubstr(path + ":3: field 'value': wrong number of fields"));
  EXPECT_THAT(read_value("name,value\na,1,2\n"),
              HasSubstr(path + ":2: field '#3': wrong number of fields"));
  EXPECT_THAT(
      read_value("name,value\na,x1\n"),
      HasSubstr(path + ":2: field 'value': 'x1' is not a finite number"));
  EXPECT_THAT(read_value("name,value\na,NaN\n"),
              HasSubstr(path + ":2: field 'value': 'NaN' is not a finite"));
  EXPECT_THAT(read_value("name,value\na,\n"),
              HasSubstr(path + ":2: field 'value': empty"));
  EXPECT_THAT(read_value("name,other\n"),
              HasSubstr(path + ":1: field 'other': unknown column"));
  EXPECT_THAT(read_value("name,name\n"),
              HasSubstr(path + ":1: field 'name': column appears twice"));
  EXPECT_THAT(read_value("# only a comment\n"), HasSubstr("no header line"));
  EXPECT_THAT(InputErrorOf([&]() { CsvTable::Read(dir / "missing.csv", {}); }),
              HasSubstr("missing.csv: cannot open"));
}

}  // namespace
}  // namespace aat
